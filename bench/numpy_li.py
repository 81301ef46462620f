#!/usr/bin/python3
"""The side-by-side reference for `triax calibrate mag`: numpy.loadtxt, then the same
Li & Griffiths fit (mean-centred) in numpy. Run with Debian's /usr/bin/python3 and
python3-numpy:  farm-bench --vs '/usr/bin/python3 bench/numpy_li.py FILE' -- build/triax calibrate mag FILE -o /tmp/c.json
"""
import sys

import numpy as np


def li_fit(x):
    mean = x.mean(axis=0)
    u = x - mean
    s = np.sqrt((u * u).sum(axis=1).mean())
    u = u / s
    X, Y, Z = u[:, 0], u[:, 1], u[:, 2]
    D = np.column_stack([X * X, Y * Y, Z * Z, 2 * Y * Z, 2 * X * Z, 2 * X * Y, 2 * X, 2 * Y, 2 * Z, np.ones_like(X)])
    S = D.T @ D
    C1 = np.array([[-1, 1, 1], [1, -1, 1], [1, 1, -1]], dtype=float)
    C = np.zeros((6, 6))
    C[:3, :3] = C1
    C[3:, 3:] = -4 * np.eye(3)
    S11, S12, S22 = S[:6, :6], S[:6, 6:], S[6:, 6:]
    T = np.linalg.solve(S22, S12.T)
    w, V = np.linalg.eig(np.linalg.solve(C, S11 - S12 @ T))
    v1 = np.real(V[:, np.argmax(np.real(w))])
    v2 = -T @ v1
    M = np.array([[v1[0], v1[5], v1[4]], [v1[5], v1[1], v1[3]], [v1[4], v1[3], v1[2]]])
    n = v2[:3]
    if np.linalg.eigvalsh(M).max() <= 0:
        M, n, d = -M, -n, -v2[3]
    else:
        d = v2[3]
    c = -np.linalg.solve(M, n)
    level = c @ M @ c - d
    return mean + s * c, M / (s * s) / level


def main():
    data = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
    centre, metric = li_fit(data[:, 7:10])
    print("b =", centre)


if __name__ == "__main__":
    main()
