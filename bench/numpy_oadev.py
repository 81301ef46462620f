#!/usr/bin/python3
"""Side-by-side reference for `triax allan`: a careful numpy overlapping ADEV (allantools'
algorithm: phase = cumsum, then second differences per averaging factor), on the first
three columns of an (N, K) .npy file, with the same factors as triax (per decade 10).
Usage: /usr/bin/python3 bench/numpy_oadev.py FILE.npy RATE
"""
import sys

import numpy as np


def factors(n, per_decade=10):
    out = []
    k = 0
    while True:
        m = int(np.floor(10 ** (k / per_decade) + 1e-9))
        if m > (n - 1) // 2:
            return out
        if not out or out[-1] != m:
            out.append(m)
        k += 1


def oadev(y, ms):
    x = np.concatenate(([0.0], np.cumsum(y - y[0])))
    out = []
    for m in ms:
        d = x[2 * m:] - 2 * x[m:-m] + x[:-2 * m]
        out.append(np.sqrt(np.dot(d, d) / (2 * len(d))) / m)
    return out


def main():
    data = np.load(sys.argv[1], mmap_mode="r")
    ms = factors(data.shape[0])
    for axis in range(3):
        dev = oadev(np.asarray(data[:, axis], dtype=np.float64), ms)
    print(len(ms), dev[0], dev[-1])


if __name__ == "__main__":
    main()
