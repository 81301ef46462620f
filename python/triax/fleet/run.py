"""Fleet calibration on Dask: every unit's `triax calibrate` on a cluster's workers, one table of
results, the failures with their reasons and the units unlike the rest."""
from __future__ import annotations

import datetime
import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Optional, Union

from .inputs import Unit, content_hash, units_of
from .outliers import fleet_statistics, mark_outliers
from .records import UnitStore, write_atomically
from .table import COLUMNS, unit_rows
from .unit_task import SENSORS, calibrate_unit

DEFAULT_OUTLIER_Z = 5.0


@dataclass
class Progress:
    """What the on_progress callback is told after each unit."""
    total: int
    done: int = 0
    failed: int = 0
    reused: int = 0
    started: float = field(default_factory=time.monotonic)

    @property
    def rate(self) -> float:
        """Units calibrated (not reused) per second."""
        elapsed = time.monotonic() - self.started
        return (self.done - self.reused) / elapsed if elapsed > 0 else 0.0


def flags_to_args(flags: dict[str, Any]) -> list[str]:
    """method="li" -> --method li; gyro_static=True -> --gyro-static; False and None are left out."""
    args: list[str] = []
    for key, value in flags.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            for v in value:
                args += [flag, str(v)]
        else:
            args += [flag, str(value)]
    return args


def _check_flags(args: list[str]) -> None:
    for a in args:
        if a in ("-o", "--output") or a.startswith("--output="):
            raise ValueError("the output is the fleet's (RESULTS/units/UNIT.json): give no -o among calibrate's flags")


def _flags_key(sensor: str, args: list[str]) -> str:
    return hashlib.sha256(json.dumps([sensor, args]).encode()).hexdigest()[:16]


def _reusable(found, sha: str, sensor: str, args: list[str], version: str, retry_failed: bool) -> bool:
    if found is None:
        return False
    record, _ = found
    same = (record.get("sha256") == sha and record.get("sensor") == sensor and record.get("flags") == args
            and record.get("triax_version") == version)
    failed = record.get("exit_status") != 0 or record.get("failure") is not None
    return same and not (failed and (retry_failed or record.get("transient")))


def _outcome(future) -> tuple[Optional[dict], Optional[str]]:
    """A finished task's result, or (None, why it has none). A result lost with its worker
    after it was computed is waited for: the scheduler computes it again."""
    from distributed.scheduler import KilledWorker

    try:
        return future.result(), None
    except KilledWorker:
        return None, KILLED
    except Exception as e:  # the task itself raised: a bug outside the library's errors
        return None, f"{type(e).__name__}: {e}"


KILLED = ("the worker calibrating this unit died each time it was tried (the library crashed or ran out of memory "
          "on it)")


def _start_cluster(workers: Optional[int], scheduler: Optional[str]):
    """A client of the cluster at `scheduler`, else of a LocalCluster of `workers` processes of
    one thread each (this machine's cores by default)."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    # Port 0 for its web server: a second fleet on the machine would otherwise complain of 8787.
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR)
    return Client(cluster), cluster


def calibrate(paths: Union[str, Iterable[str]], sensor: str, client=None, *, results: Optional[str] = None,
              workers: Optional[int] = None, scheduler: Optional[str] = None, unit_from: Optional[str] = None,
              outlier_z: float = DEFAULT_OUTLIER_Z, retry_failed: bool = False, args: Iterable[str] = (),
              on_progress: Optional[Callable[[Progress], None]] = None, **flags):
    """Calibrates every unit as `triax calibrate SENSOR FILE [flags]` does and returns the fleet's
    table (a pandas DataFrame, the columns of fleet.csv and `reused`).

    paths: folders, globs, list files or recordings. client: a distributed.Client (else one of a
    LocalCluster of `workers` processes, or of the cluster at `scheduler`). results: the folder
    of units/, fleet.csv and fleet.json; units already there with the same input and flags are not
    redone. flags: calibrate's flags (method="li" -> --method li), or `args` as on the command line.
    """
    import pandas

    import triax

    if sensor not in SENSORS:
        raise ValueError(f"sensor {sensor!r}: expected one of {', '.join(SENSORS)}")
    if isinstance(paths, str):
        paths = [paths]
    cal_args = list(args) + flags_to_args(flags)
    _check_flags(cal_args)
    units = units_of(paths, unit_from)
    store = UnitStore(results) if results else None
    version = triax.__version__
    progress = Progress(total=len(units))
    rows: dict[str, list[dict[str, Any]]] = {}
    reused: set[str] = set()

    def finish(unit: Unit, record: dict[str, Any], cal: Optional[str], was_reused: bool) -> None:
        rows[unit.name] = unit_rows(unit.name, unit.path, sensor, record["exit_status"], cal, record["stderr"],
                                    record.get("failure"))
        progress.done += 1
        progress.failed += any(r["status"] == "failed" for r in rows[unit.name])
        if was_reused:
            reused.add(unit.name)
            progress.reused += 1
        if on_progress:
            on_progress(progress)

    todo: list[tuple[Unit, str]] = []
    for unit in units:
        sha = content_hash(unit.path)
        found = store.load(unit.name) if store else None
        if _reusable(found, sha, sensor, cal_args, version, retry_failed):
            finish(unit, found[0], found[1], True)
        else:
            todo.append((unit, sha))

    started = datetime.datetime.now(datetime.timezone.utc)
    if todo:
        own_client = client is None  # made here (for a LocalCluster or --scheduler): closed here
        own_cluster = None
        if own_client:
            client, own_cluster = _start_cluster(workers, scheduler)
        try:
            _run_on_cluster(client, todo, sensor, cal_args, version, store, finish)
        finally:
            if own_client:
                client.close()
            if own_cluster is not None:
                own_cluster.close()

    table = [r for unit in units for r in rows[unit.name]]
    stats = fleet_statistics(table)
    mark_outliers(table, stats, outlier_z)
    frame = pandas.DataFrame(table, columns=COLUMNS)
    frame["reused"] = frame["unit"].isin(reused)
    if store:
        _write_fleet(results, frame, sensor, cal_args, version, outlier_z, stats, started)
    return frame


def _run_on_cluster(client, todo, sensor, cal_args, version, store, finish) -> None:
    """Submits every unit, saves each result as it arrives; Ctrl-C cancels the rest and keeps
    what finished. A worker that dies costs only the units it held: the scheduler tries them
    elsewhere (up to distributed.scheduler.allowed-failures times), and those it gives up on are
    tried once more each alone, so that a unit that crashes the library takes no other with it."""
    from distributed import as_completed, wait

    flags_key = _flags_key(sensor, cal_args)

    def submit(unit, sha, suffix=""):
        return client.submit(calibrate_unit, unit.name, os.path.abspath(unit.path), sensor, cal_args,
                             key=f"triax-fleet-{unit.name}-{sha[:12]}-{flags_key}{suffix}", pure=False)

    def save(result, failure, unit, sha) -> None:
        record = {"unit": unit.name, "input": unit.path, "sha256": sha, "sensor": sensor, "flags": cal_args,
                  "triax_version": version, "finished": datetime.datetime.now(datetime.timezone.utc).isoformat()}
        cal = None
        if result is not None:
            cal = result["cal"]
            record.update(exit_status=result["exit_status"], stdout=result["stdout"], stderr=result["stderr"],
                          failure=None, transient=False)
        else:
            record.update(exit_status=-1, stdout="", stderr="", failure=failure, transient=failure == KILLED)
        if store:
            store.save(record, cal)
        finish(unit, record, cal, False)

    futures = {}
    for unit, sha in todo:
        f = submit(unit, sha)
        futures[f.key] = (f, unit, sha)
    suspects = []
    try:
        for f in as_completed([f for f, _, _ in futures.values()]):
            _, unit, sha = futures[f.key]
            result, failure = _outcome(f)
            f.release()
            if failure == KILLED:
                suspects.append((unit, sha))
            else:
                save(result, failure, unit, sha)
        for unit, sha in suspects:
            f = submit(unit, sha, "-alone")
            futures[f.key] = (f, unit, sha)
            wait(f)
            save(*_outcome(f), unit, sha)
            f.release()
    except BaseException:
        client.cancel([f for f, _, _ in futures.values()])
        raise


def _write_fleet(results, frame, sensor, cal_args, version, outlier_z, stats, started) -> None:
    counts = summary_counts(frame)
    summary = {"triax_version": version, "sensor": sensor, "flags": cal_args, "outlier_z": outlier_z,
               "started": started.isoformat(), "finished": datetime.datetime.now(datetime.timezone.utc).isoformat(),
               "counts": counts, "statistics": stats}
    write_atomically(os.path.join(results, "fleet.csv"), frame[list(COLUMNS)].to_csv(index=False, float_format="%.17g"))
    write_atomically(os.path.join(results, "fleet.json"), json.dumps(summary, indent=1) + "\n")


def _unit_status(statuses) -> str:
    """A unit is failed when any of its sensors failed, warn when any warned."""
    s = set(statuses)
    return "failed" if "failed" in s else "warn" if "warn" in s else "ok"


def summary_counts(frame) -> dict[str, int]:
    by_unit = frame.groupby("unit")
    status = by_unit["status"].agg(_unit_status)
    return {"units": int(len(status)), "ok": int((status == "ok").sum()), "warn": int((status == "warn").sum()),
            "failed": int((status == "failed").sum()), "outliers": int(by_unit["outlier"].any().sum()),
            "reused": int(by_unit["reused"].any().sum())}
