#!/usr/bin/python3
"""calibrate_mag from Python on a 10^6 x 3 float64 array, to set beside the C++ figure
(build/bench/triax_bench --benchmark_filter=LiCalibration). Run with PYTHONPATH=build/python."""
import time

import numpy as np

import triax

rng = np.random.default_rng(1)
d = rng.normal(size=(1_000_000, 3))
mag = (40 * d / np.linalg.norm(d, axis=1, keepdims=True)) @ np.diag([1.2, 0.9, 1.05]) + [150, -30, 10]
mag += rng.normal(scale=0.2, size=mag.shape)
triax.calibrate_mag(mag, method="li")  # warm-up; li, as the C++ benchmark it is set beside
times = []
for _ in range(30):
    start = time.perf_counter()
    triax.calibrate_mag(mag, method="li")
    times.append(time.perf_counter() - start)
print(f"calibrate_mag(method=\"li\") 1e6 x 3 from Python: median {1e3 * np.median(times):.2f} ms, min {1e3 * min(times):.2f} ms")
