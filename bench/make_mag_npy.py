"""Writes a long magnetometer recording as .npy for the streaming benchmark.

/usr/bin/python3 bench/make_mag_npy.py OUT.npy [ROWS]: ROWS x 3 float64 samples of a
slowly tumbling sensor (hard and soft iron, 0.3 uT noise), in blocks so that the script
itself stays small in memory.
"""
import sys

import numpy as np


def main():
    out = sys.argv[1]
    rows = int(sys.argv[2]) if len(sys.argv) > 2 else 10_000_000
    rng = np.random.default_rng(1)
    a_inv = np.array([[1.08, 0.03, -0.02], [0.0, 0.95, 0.04], [0.0, 0.0, 1.01]])
    b = np.array([25.0, -40.0, 12.0])
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, 3), }" % rows
    header = header.ljust(118) + "\n"
    with open(out, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode())
        block = 1_000_000
        for start in range(0, rows, block):
            n = min(block, rows - start)
            t = np.arange(start, start + n) * 0.01
            # A smooth path over the sphere: azimuth and elevation at incommensurate rates.
            az, el = 0.37 * t, np.arcsin(np.sin(0.113 * t))
            u = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)
            h = 48.0 * u @ a_inv.T + b + rng.normal(0, 0.3, (n, 3))
            f.write(h.astype("<f8").tobytes())


if __name__ == "__main__":
    main()
