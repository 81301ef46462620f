"""triax.fleet on a LocalCluster: every unit as the CLI calibrates it, the failures and the outlier
named, re-runs that redo nothing, and a worker killed mid-run that loses no unit."""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile

import pytest

distributed = pytest.importorskip("distributed")
pandas = pytest.importorskip("pandas")

import triax  # noqa: E402
import triax.fleet  # noqa: E402

TRIAX = os.environ.get("TRIAX_BINARY", "triax")
UNITS = 24


def simulate(*args):
    subprocess.run([TRIAX, "simulate", *args], check=True, stdout=subprocess.DEVNULL)


def cli_cal(path, sensor, flags, out):
    """What `triax calibrate` writes for the file, as the user would run it."""
    subprocess.run([TRIAX, "calibrate", sensor, path, "-o", out, *flags], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    with open(out) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       silence_logs=50)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.fixture(scope="module")
def fleet():
    """24 magnetometer units of random calibration (hard iron 30 uT in a random direction), one
    planted with ten times that, one whose file breaks off in a bad number."""
    d = tempfile.mkdtemp(prefix="triax-fleet-test-")
    units = os.path.join(d, "units")
    os.makedirs(units)
    for s in range(1, UNITS + 1):
        simulate("tumble", "--seed", str(s), "--duration", "30", "--sensors", "mag", "-o",
                 os.path.join(units, f"unit-{s:02d}.csv"))
    simulate("tumble", "--seed", "1000", "--duration", "30", "--sensors", "mag", "--hard-iron", "300", "-o",
             os.path.join(units, "unit-planted.csv"))
    with open(os.path.join(units, "unit-01.csv")) as f:
        head = "".join(f.readlines()[:60])
    with open(os.path.join(units, "unit-broken.csv"), "w") as f:
        f.write(head + "0.6,12.5,1e999x,3\n")
    yield units
    shutil.rmtree(d, ignore_errors=True)


def test_every_unit_as_the_cli_the_failure_and_the_outlier_named_and_a_rerun_redoes_nothing(client, fleet, tmp_path):
    results = str(tmp_path / "results")
    flags = {"method": "li"}
    table = triax.fleet.calibrate(fleet, "mag", client, results=results, **flags)
    names = sorted(os.path.splitext(n)[0] for n in os.listdir(fleet))
    assert sorted(table["unit"]) == names
    assert not table["reused"].any()

    broken = table[table["unit"] == "unit-broken"].iloc[0]
    assert broken["status"] == "failed"
    assert "unit-broken.csv:61:" in broken["reason"] and "expected a number" in broken["reason"]
    assert not os.path.exists(os.path.join(results, "units", "unit-broken.json"))

    assert list(table[table["outlier"]]["unit"]) == ["unit-planted"]
    assert "b_" in table[table["unit"] == "unit-planted"].iloc[0]["outlier_reason"]

    # The same A and b to the last bit as the executable's, in the unit's CAL.json and the table.
    for _, row in table[table["status"] != "failed"].iterrows():
        path = os.path.join(fleet, row["unit"] + ".csv")
        cli = cli_cal(path, "mag", ["--method", "li"], str(tmp_path / "cli.json"))["magnetometer"]
        with open(os.path.join(results, "units", row["unit"] + ".json")) as f:
            mine = json.load(f)["magnetometer"]
        assert mine["A"] == cli["A"] and mine["b"] == cli["b"], row["unit"]
        assert [row["b_x"], row["b_y"], row["b_z"]] == cli["b"], (row["unit"], [row["b_x"], row["b_y"], row["b_z"]], cli["b"], mine["b"])
        assert [[row[f"A_{i}{j}"] for j in range(3)] for i in range(3)] == cli["A"]

    # fleet.csv round-trips every double; fleet.json has the flags, the version and the counts.
    import pandas
    csv = pandas.read_csv(os.path.join(results, "fleet.csv"), float_precision="round_trip")
    assert list(csv["b_x"].fillna(0)) == list(table["b_x"].fillna(0))
    with open(os.path.join(results, "fleet.json")) as f:
        summary = json.load(f)
    assert summary["flags"] == ["--method", "li"] and summary["triax_version"] == triax.__version__
    assert summary["counts"] == {"units": UNITS + 2, "ok": UNITS + 1 - summary["counts"]["warn"],
                                 "warn": summary["counts"]["warn"], "failed": 1, "outliers": 1, "reused": 0}

    again = triax.fleet.calibrate(fleet, "mag", client, results=results, **flags)
    assert again["reused"].all()
    assert again.drop(columns="reused").equals(table.drop(columns="reused"))

    # Other flags are another calibration: redone.
    other = triax.fleet.calibrate(fleet, "mag", client, results=results, method="merayo")
    assert not other["reused"].any()


def test_a_changed_recording_is_redone(client, fleet, tmp_path):
    units = tmp_path / "units"
    units.mkdir()
    for n in ("unit-01.csv", "unit-02.csv", "unit-03.csv"):
        shutil.copy(os.path.join(fleet, n), units / n)
    results = str(tmp_path / "results")
    triax.fleet.calibrate(str(units), "mag", client, results=results)
    shutil.copy(os.path.join(fleet, "unit-04.csv"), units / "unit-02.csv")
    again = triax.fleet.calibrate(str(units), "mag", client, results=results)
    assert dict(zip(again["unit"], again["reused"])) == {"unit-01": True, "unit-02": False, "unit-03": True}


def test_a_worker_killed_mid_run_loses_no_unit(fleet, tmp_path):
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       silence_logs=50)
    killed = []
    with distributed.Client(cluster) as c:
        pids = list(c.run(os.getpid).values())

        def kill_one(progress):
            if progress.done == 3 and not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        table = triax.fleet.calibrate(os.path.join(fleet, "unit-*.csv"), "mag", c, results=str(tmp_path / "r"),
                                      on_progress=kill_one)
        after = list(c.run(os.getpid).values())
    cluster.close()
    assert killed and killed[0] not in after  # the nanny started another worker
    assert len(table) == UNITS + 2
    assert set(table[table["status"] == "failed"]["unit"]) == {"unit-broken"}
    assert all(os.path.exists(tmp_path / "r" / "units" / f"{u}.json") for u in table["unit"] if u != "unit-broken")


def test_every_sensor_kind_gives_its_rows(client, tmp_path):
    units = tmp_path / "units"
    units.mkdir()
    for s in (1, 2):
        simulate("imu", "--seed", str(s), "-o", str(units / f"imu-{s}.csv"))
        simulate("thermal", "--seed", str(s), "--duration", "900", "-o", str(units / f"warm-{s}.csv"))
    imu = triax.fleet.calibrate(str(units / "imu-*.csv"), "imu", client)
    assert sorted(zip(imu["unit"], imu["sensor"])) == [(f"imu-{s}", k) for s in (1, 2) for k in ("accel", "gyro", "mag")]
    cli = cli_cal(str(units / "imu-1.csv"), "imu", [], str(tmp_path / "imu.json"))
    row = imu[(imu["unit"] == "imu-1") & (imu["sensor"] == "gyro")].iloc[0]
    assert [row["b_x"], row["b_y"], row["b_z"]] == cli["gyroscope"]["b"]
    # The gyroscope's figure is its misfit over the turns, not a norm it does not have.
    misfit = cli["gyroscope"]["statistics"]["turn_misfit_rad"]
    assert [row["turn_misfit_before_rad"], row["turn_misfit_after_rad"]] == [misfit["before"], misfit["after"]]
    assert pandas.isna(row["rms_before"]) and pandas.isna(row["rms_after"])
    accel = imu[(imu["unit"] == "imu-1") & (imu["sensor"] == "accel")].iloc[0]
    assert accel["rms_after"] == cli["accelerometer"]["statistics"]["norm_rms_after"] > 0
    assert pandas.isna(accel["turn_misfit_after_rad"])

    warm = triax.fleet.calibrate(str(units / "warm-*.csv"), "thermal", client)
    assert set(warm["sensor"]) == {"accel", "gyro"} and (warm["status"] != "failed").all()
    cli = cli_cal(str(units / "warm-2.csv"), "thermal", [], str(tmp_path / "warm.json"))["thermal"]["gyroscope"]
    row = warm[(warm["unit"] == "warm-2") & (warm["sensor"] == "gyro")].iloc[0]
    assert [row[f"c{k}_y"] for k in range(cli["order"] + 1)] == cli["coefficients"][1]


def test_inputs_from_lists_globs_and_patterns(fleet, tmp_path):
    listing = tmp_path / "units.txt"
    listing.write_text("# two units\n" + os.path.join(fleet, "unit-01.csv") + "\n" + os.path.join(fleet, "unit-02.csv")
                       + "\n")
    assert [u.name for u in triax.fleet.units_of([str(listing)])] == ["unit-01", "unit-02"]
    assert len(triax.fleet.units_of([os.path.join(fleet, "unit-1*.csv")])) == 10
    assert [u.name for u in triax.fleet.units_of([os.path.join(fleet, "unit-0[12].csv")], r"unit-(\d+)")] == ["01", "02"]
    bad = tmp_path / "bad.txt"
    bad.write_text(os.path.join(fleet, "unit-01.csv") + "\nno-such-file.csv\n")
    with pytest.raises(triax.fleet.FleetInputError, match=r"bad.txt:2: 'no-such-file.csv' is not a file"):
        triax.fleet.units_of([str(bad)])
    with pytest.raises(triax.fleet.FleetInputError, match="named by two files"):
        triax.fleet.units_of([os.path.join(fleet, "unit-0[12].csv")], r"unit-")
    with pytest.raises(triax.fleet.FleetInputError, match="matches no file"):
        triax.fleet.units_of([os.path.join(fleet, "nothing-*.csv")])


def test_the_command_line(client, fleet, tmp_path):
    env = dict(os.environ)
    base = [sys.executable, "-m", "triax.fleet", "calibrate", "mag"]
    results = str(tmp_path / "cli")
    run = subprocess.run(base + [os.path.join(fleet, "unit-0*.csv"), "-o", results, "--workers", "1", "--method",
                                 "li", "--field=48"], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("fleet of 9 units: 9 ok, 0 warn, 0 failed, 0 outliers (0 reused")
    assert run.stderr == ""  # no progress bar when not a terminal
    with open(os.path.join(results, "fleet.json")) as f:
        assert json.load(f)["flags"] == ["--method", "li", "--field=48"]
    # Joining a running cluster instead of starting one.
    joined = subprocess.run(base + [os.path.join(fleet, "unit-1*.csv"), "-o", str(tmp_path / "joined"), "--scheduler",
                                    client.scheduler.address], capture_output=True, text=True, env=env)
    assert joined.returncode == 0 and joined.stdout.startswith("fleet of 10 units: 10 ok"), joined.stderr
    bogus = subprocess.run(base + [fleet, "-o", results, "--bogus", "1"], capture_output=True, text=True, env=env)
    assert bogus.returncode == 2 and "--bogus is an option neither of the fleet nor of `triax calibrate mag`" in bogus.stderr
    output = subprocess.run(base + [fleet, "-o", results, "--output-format", "x", "-o", "y"], capture_output=True,
                            text=True, env=env)
    assert output.returncode == 2


def test_run_command_prints_what_the_executable_prints(fleet, tmp_path):
    path = os.path.join(fleet, "unit-05.csv")
    exe = subprocess.run([TRIAX, "calibrate", "mag", path, "-o", str(tmp_path / "a.json")], capture_output=True,
                         text=True)
    status, out, err = triax.run_command(["calibrate", "mag", path, "-o", str(tmp_path / "a.json")])
    assert (status, out, err) == (exe.returncode, exe.stdout, exe.stderr)
    status, out, err = triax.run_command(["calibrate", "mag", str(tmp_path / "none.csv"), "-o", "x.json"])
    assert status == 2 and out == "" and "none.csv: cannot open" in err


def crash_on_unit_03(unit, path, sensor, flags):
    """The library crashing the process on one unit (as a segmentation fault would)."""
    from triax.fleet.unit_task import calibrate_unit

    if unit == "unit-03":
        os._exit(139)
    return calibrate_unit(unit, path, sensor, flags)


def test_a_unit_that_crashes_its_worker_is_a_failure_with_the_reason(fleet, tmp_path, monkeypatch):
    import dask

    import triax.fleet.run

    monkeypatch.setattr(triax.fleet.run, "calibrate_unit", crash_on_unit_03)
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                           silence_logs=50)
        with distributed.Client(cluster) as c:
            table = triax.fleet.calibrate(os.path.join(fleet, "unit-0*.csv"), "mag", c, results=str(tmp_path / "r"))
        cluster.close()
    assert len(table) == 9
    crashed = table[table["unit"] == "unit-03"].iloc[0]
    assert crashed["status"] == "failed" and "the worker calibrating this unit died" in crashed["reason"]
    others = table[table["unit"] != "unit-03"]
    assert (others["status"] == "ok").all(), list(others["reason"])
    with open(tmp_path / "r" / "units" / "unit-03.record.json") as f:
        assert json.load(f)["transient"] is True  # tried again by the next run


def test_ctrl_c_keeps_every_finished_unit(fleet, tmp_path):
    import time

    results = tmp_path / "r"
    run = subprocess.Popen([sys.executable, "-m", "triax.fleet", "calibrate", "mag", fleet, "-o", str(results),
                            "--workers", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    units = results / "units"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(units.glob("*.record.json")) if units.exists() else []) < 3:
        time.sleep(0.02)
    run.send_signal(signal.SIGINT)
    out, err = run.communicate(timeout=60)
    assert run.returncode == 130, (out, err)
    assert "interrupted; every finished unit is in" in err
    records = sorted(units.glob("*.record.json"))
    assert 3 <= len(records) < UNITS + 2  # stopped part way
    assert not list(units.glob(".tmp-*"))  # nothing half-written
    for r in records:
        record = json.loads(r.read_text())
        if record["exit_status"] == 0:
            json.loads((units / (record["unit"] + ".json")).read_text())
    again = triax.fleet.calibrate(fleet, "mag", results=str(results), workers=1)
    assert again["reused"].sum() == len(records) and len(again) == UNITS + 2
