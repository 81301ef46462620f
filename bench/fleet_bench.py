#!/usr/bin/env python3
"""Fleet calibration on this machine: N simulated 2-minute magnetometer units (100 Hz tumbles)
through `python3 -m triax.fleet calibrate` on a LocalCluster, against a plain shell loop over
`triax calibrate` (one process per unit), both with the default (ml) method.

    PYTHONPATH=build/python /usr/bin/python3 bench/fleet_bench.py build/triax [--units 1000] [--dir /tmp/fleet-bench]
"""
import argparse
import os
import shutil
import subprocess
import sys
import time


def main():
    p = argparse.ArgumentParser()
    p.add_argument("triax")
    p.add_argument("--units", type=int, default=1000)
    p.add_argument("--dir", default="/tmp/triax-fleet-bench")
    p.add_argument("--workers", type=int, nargs="+", default=[2, 1])
    a = p.parse_args()
    units = os.path.join(a.dir, "units")
    if not os.path.isdir(units) or len(os.listdir(units)) != a.units:
        shutil.rmtree(units, ignore_errors=True)
        os.makedirs(units)
        t = time.perf_counter()
        for k in range(a.units):
            subprocess.run([a.triax, "simulate", "tumble", "--seed", str(k + 1), "--duration", "120", "--sensors", "mag",
                            "-o", os.path.join(units, f"unit-{k:05d}.csv")], check=True, stdout=subprocess.DEVNULL)
        print(f"simulated {a.units} units in {time.perf_counter() - t:.1f} s", file=sys.stderr)
    size = sum(os.path.getsize(os.path.join(units, n)) for n in os.listdir(units))
    print(f"{a.units} units, 12,000 samples each, {size / 1e6:.0f} MB")

    for w in a.workers:
        results = os.path.join(a.dir, f"results-{w}")
        shutil.rmtree(results, ignore_errors=True)
        t = time.perf_counter()
        run = subprocess.run([sys.executable, "-m", "triax.fleet", "calibrate", "mag", units, "-o", results,
                              "--workers", str(w)], capture_output=True, text=True)
        dt = time.perf_counter() - t
        print(f"triax.fleet, {w} worker{'s' if w > 1 else ''}: {dt:.1f} s, {a.units / dt:.1f} units/s "
              f"(exit {run.returncode}: {run.stdout.splitlines()[0] if run.stdout else run.stderr[-300:]})")
        t = time.perf_counter()
        again = subprocess.run([sys.executable, "-m", "triax.fleet", "calibrate", "mag", units, "-o", results,
                                "--workers", str(w)], capture_output=True, text=True)
        print(f"  the same again (every unit reused): {time.perf_counter() - t:.1f} s (exit {again.returncode})")

    out = os.path.join(a.dir, "loop")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    script = f'for f in "{units}"/*.csv; do "{a.triax}" calibrate mag "$f" -o "{out}/$(basename "$f" .csv).json" > /dev/null; done'
    t = time.perf_counter()
    subprocess.run(["bash", "-c", script], check=True)
    dt = time.perf_counter() - t
    print(f"shell loop over triax calibrate: {dt:.1f} s, {a.units / dt:.1f} units/s")


if __name__ == "__main__":
    main()
