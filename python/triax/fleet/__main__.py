"""python3 -m triax.fleet calibrate SENSOR INPUTS... -o RESULTS [calibrate's flags] | report RESULTS"""
from __future__ import annotations

import argparse
import re
import sys

USAGE = """python3 -m triax.fleet calibrate mag|accel|gyro|imu|thermal INPUTS... -o RESULTS [calibrate's flags]
                          [--workers N | --scheduler ADDRESS] [--unit-from REGEX] [--outlier-z Z] [--retry-failed]
       python3 -m triax.fleet report RESULTS [-o fleet.html]

INPUTS: folders (their recordings), globs, list files (a path per line) or recordings; a unit is
named by its file's stem, or by what --unit-from's regular expression matches in its path.
calibrate's flags are those of `triax calibrate SENSOR --help` and go to every unit."""

# The fleet's own options; the rest of the command line is calibrate's.
OWN_VALUE_OPTIONS = {"-o", "--output", "--workers", "--scheduler", "--unit-from", "--outlier-z"}
OWN_FLAGS = {"--retry-failed", "-h", "--help"}


def _calibrate_options(sensor: str) -> tuple[set[str], set[str]]:
    """The options of `triax calibrate SENSOR`, from its help: (all, those that take a value)."""
    import triax

    _, text, _ = triax.run_command(["calibrate", sensor, "--help"])
    every, valued = set(), set()
    for line in text.splitlines():
        m = re.match(r"^\s{2}((?:-\w,)?--[\w-]+)( [A-Z\[][^ ]*(?: [A-Z]+)*)?(?:\s{2,}|$)", line)
        if m:
            names = m.group(1).split(",")
            every.update(names)
            if m.group(2):
                valued.update(names)
    return every, valued


def _split(argv: list[str], sensor: str) -> tuple[list[str], list[str]]:
    """(the fleet's arguments, calibrate's flags)."""
    every, takes_value = _calibrate_options(sensor)
    own, theirs = [], []
    k = 0
    while k < len(argv):
        a = argv[k]
        name = a.split("=", 1)[0]
        if name in OWN_VALUE_OPTIONS or name in OWN_FLAGS or not a.startswith("-"):
            target = own
        elif name in every:
            target = theirs
        else:
            raise ValueError(f"{name} is an option neither of the fleet nor of `triax calibrate {sensor}` "
                             f"(see its --help)")
        target.append(a)
        if "=" not in a and (name in OWN_VALUE_OPTIONS or name in takes_value) and k + 1 < len(argv):
            target.append(argv[k + 1])
            k += 1
        k += 1
    return own, theirs


class ProgressBar:
    """"fleet: 120/1000 units, 3 failed, 41.2 units/s" on a terminal; nothing when piped."""

    def __init__(self):
        self.shown = sys.stderr.isatty()

    def __call__(self, p) -> None:
        if self.shown:
            sys.stderr.write(f"\rfleet: {p.done}/{p.total} units, {p.failed} failed"
                             + (f", {p.reused} reused" if p.reused else "") + f", {p.rate:.1f} units/s\033[K")
            sys.stderr.flush()

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")


def _calibrate(argv: list[str]) -> int:
    from . import FleetInputError, calibrate, summary_counts

    if not argv or argv[0] in ("-h", "--help"):
        print(USAGE)
        return 0 if argv else 2
    sensor = argv[0]
    parser = argparse.ArgumentParser(prog="python3 -m triax.fleet calibrate", usage=USAGE)
    parser.add_argument("inputs", nargs="+")
    parser.add_argument("-o", "--output", required=True, help="the results folder")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="processes of a LocalCluster on this machine (default: its cores)")
    where.add_argument("--scheduler", help="the address of a running Dask scheduler, tcp://HOST:8786")
    parser.add_argument("--unit-from", help="a regular expression whose (first group's) match in the path names the unit")
    parser.add_argument("--outlier-z", type=float, default=5.0, help="robust z beyond which a unit is an outlier")
    parser.add_argument("--retry-failed", action="store_true", help="redo the units that failed last time")
    from .unit_task import SENSORS

    if sensor not in SENSORS:
        parser.error(f"sensor {sensor!r}: expected one of {', '.join(SENSORS)}")
    try:
        own, theirs = _split(argv[1:], sensor)
    except ValueError as e:
        parser.error(str(e))
    a = parser.parse_args(own)
    if a.workers is not None and a.workers < 1:
        parser.error("--workers: at least 1")
    bar = ProgressBar()
    try:
        frame = calibrate(a.inputs, sensor, results=a.output, workers=a.workers, scheduler=a.scheduler,
                          unit_from=a.unit_from, outlier_z=a.outlier_z, retry_failed=a.retry_failed, args=theirs,
                          on_progress=bar)
    except (FleetInputError, ValueError, OSError) as e:
        bar.close()
        print(f"triax.fleet: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        bar.close()
        print(f"triax.fleet: interrupted; every finished unit is in {a.output}/units", file=sys.stderr)
        return 130
    bar.close()
    c = summary_counts(frame)
    print(f"fleet of {c['units']} units: {c['ok']} ok, {c['warn']} warn, {c['failed']} failed, {c['outliers']} "
          f"outliers ({c['reused']} reused from an earlier run); table in {a.output}/fleet.csv")
    for _, r in frame[frame["status"] == "failed"].head(20).iterrows():
        print(f"  failed {r['unit']} ({r['sensor']}): {r['reason']}")
    for _, r in frame[frame["outlier"]].head(20).iterrows():
        print(f"  outlier {r['unit']} ({r['sensor']}): {r['outlier_reason']}")
    return 1 if c["failed"] else 0


def _report(argv: list[str]) -> int:
    from . import report

    parser = argparse.ArgumentParser(prog="python3 -m triax.fleet report")
    parser.add_argument("results")
    parser.add_argument("-o", "--output", help="the page to write (default RESULTS/fleet.html)")
    a = parser.parse_args(argv)
    try:
        path = report(a.results, a.output)
    except (ValueError, OSError) as e:
        print(f"triax.fleet: error: {e}", file=sys.stderr)
        return 2
    print(f"written to {path}")
    return 0


def main(argv: list[str]) -> int:
    if argv and argv[0] == "calibrate":
        return _calibrate(argv[1:])
    if argv and argv[0] == "report":
        return _report(argv[1:])
    print(USAGE, file=sys.stderr if argv[:1] not in (["-h"], ["--help"]) else sys.stdout)
    return 0 if argv[:1] in (["-h"], ["--help"]) else 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
