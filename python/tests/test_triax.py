"""The Python module against the CLI and against simulated truth."""
import json
import os
import subprocess
import sys
import tempfile
import threading

import numpy as np
import pytest

import triax

TRIAX = os.environ.get("TRIAX_BINARY", "triax")


def run(*args):
    subprocess.run([TRIAX, *args], check=True, stdout=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def tmp():
    with tempfile.TemporaryDirectory() as d:
        yield d


@pytest.fixture(scope="module")
def six_position(tmp):
    """A simulated six-position recording, made here for every test that reads it."""
    path = os.path.join(tmp, "six.csv")
    run("simulate", "six-position", "--seed", "4", "-o", path)
    return path


def cli_calibration(path, sensor, out):
    with open(out) as f:
        cal = json.load(f)[sensor]
    return np.array(cal["A"]), np.array(cal["b"])


def test_magnetometer_matches_the_cli(tmp):
    rec_path, cal_path = os.path.join(tmp, "tumble.csv"), os.path.join(tmp, "mag.json")
    run("simulate", "tumble", "--seed", "3", "--worst-case", "--sensors", "mag", "-o", rec_path)
    run("calibrate", "mag", rec_path, "-o", cal_path)
    A, b = cli_calibration(rec_path, "magnetometer", cal_path)
    rec = triax.read(rec_path)
    for mag in (rec.mag, np.asfortranarray(rec.mag)):
        cal = triax.calibrate_mag(mag)
        assert cal.method == "ml"
        np.testing.assert_allclose(cal.A, A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(cal.b, b, rtol=0, atol=1e-12 * np.abs(b).max())
    assert cal.norm_rms_after < cal.norm_rms_before
    assert cal.quality.model == "full" and cal.quality.coverage > 0.9
    assert cal.quality.samples_seen == mag.shape[0]
    # The honest errors (jackknife over time blocks) beside the white-noise ones, never below them.
    assert cal.quality.jackknife_blocks == 20
    assert np.all(cal.b_std >= cal.quality.b_std_white * (1 - 1e-12))
    assert cal.quality.uncertainty_ratio >= 1 - 1e-12 and cal.quality.uncertainty_reason
    hard = triax.calibrate_mag(rec.mag, model="hard", loss="cauchy")
    assert hard.quality.model == "hard" and hard.quality.loss == "cauchy"
    assert triax.calibrate_mag(rec.mag, method="li").quality is None
    with pytest.raises(ValueError, match="model"):
        triax.calibrate_mag(rec.mag, model="round")


def test_planar_magnetometer_matches_the_cli(tmp):
    # A turn on a table: the horizontal field only, as `calibrate mag --model planar`.
    yaw = np.linspace(0, 6 * np.pi, 3000)
    rng = np.random.default_rng(7)
    mag = np.column_stack([22.5 * np.cos(yaw) + 10, 18.0 * np.sin(yaw) + 20, np.full_like(yaw, -42.3)])
    mag += rng.normal(scale=0.2, size=mag.shape)
    path, cal_path = os.path.join(tmp, "flat.csv"), os.path.join(tmp, "flat.json")
    np.savetxt(path, mag, delimiter=",", header="mx,my,mz", comments="", fmt="%.17g")
    run("calibrate", "mag", path, "--model", "planar", "-o", cal_path)
    A, b = cli_calibration(path, "magnetometer", cal_path)
    cal = triax.calibrate_mag(mag, model="planar")
    assert cal.method == "planar" and cal.quality.model == "planar"
    np.testing.assert_allclose(cal.A, A, rtol=0, atol=1e-9)
    np.testing.assert_allclose(cal.b, b, rtol=0, atol=1e-9 * np.abs(b).max())
    np.testing.assert_allclose(cal.b[:2], [10, 20], atol=0.05)
    with pytest.raises(ValueError, match="planar"):
        triax.calibrate_mag(mag)


def test_accelerometer_and_gyro_match_the_cli(tmp, six_position):
    rec_path, cal_path = six_position, os.path.join(tmp, "acc.json")
    run("calibrate", "accel", rec_path, "-o", cal_path)
    run("calibrate", "gyro", rec_path, "-o", cal_path, "--update")
    rec = triax.read(rec_path)
    acc = triax.calibrate_accel(rec.accel, rec.rate, gyro=rec.gyro)
    A, b = cli_calibration(rec_path, "accelerometer", cal_path)
    assert acc.method == "six-position"
    np.testing.assert_allclose(acc.A, A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(acc.b, b, rtol=0, atol=1e-12)
    gyro = triax.calibrate_gyro(rec.gyro, rec.rate, acc=rec.accel)
    _, gyro_b = cli_calibration(rec_path, "gyroscope", cal_path)
    np.testing.assert_allclose(gyro.b, gyro_b, rtol=0, atol=1e-12)
    assert gyro.b_std is not None and acc.A_std is not None
    # The round trip through CAL.json.
    back = triax.Calibration.from_json(cal_path, "accel")
    np.testing.assert_array_equal(back.A, A)
    one = os.path.join(tmp, "one.json")
    with open(one, "w") as f:
        f.write(acc.to_json())
    np.testing.assert_array_equal(triax.Calibration.from_json(one).b, acc.b)


def test_apply_and_float32_input(tmp, six_position):
    rec_path = os.path.join(tmp, "t2.csv")
    run("simulate", "tumble", "--seed", "5", "--sensors", "mag", "-o", rec_path)
    mag = triax.read(rec_path).mag
    cal = triax.calibrate_mag(mag.astype(np.float32))
    h = cal.apply(mag)
    assert h.shape == mag.shape
    np.testing.assert_allclose(h, (cal.A @ (mag - cal.b).T).T, rtol=1e-12, atol=1e-12)
    intervals = triax.static_intervals(triax.read(six_position).accel, 100.0)
    assert len(intervals) == 6 and intervals[0].samples > 100


def test_options_out_of_range_are_refused_not_repaired(six_position):
    rec = triax.read(six_position)
    with pytest.raises(ValueError, match=r"the reference magnitude -9.81 \(gravity or field\)"):
        triax.calibrate_accel(rec.accel, rec.rate, gravity=-9.81)


def test_bad_shapes_and_nan_are_clear_errors():
    with pytest.raises(ValueError, match=r"mag: expected shape \(N, 3\), got \(10, 2\)"):
        triax.calibrate_mag(np.zeros((10, 2)))
    with pytest.raises(ValueError, match=r"mag: expected shape \(N, 3\), got \(30\)"):
        triax.calibrate_mag(np.zeros(30))
    bad = np.random.default_rng(1).normal(size=(100, 3))
    bad[17, 2] = np.nan
    with pytest.raises(ValueError, match="mag: row 17 column 2 is nan, expected finite numbers"):
        triax.calibrate_mag(bad)
    # The remedy is said in this module's words: the keyword, not the command line's flag.
    with pytest.raises(ValueError, match=r'the samples lie close to a plane.*model="planar" calibrates'):
        a = np.linspace(0, 2 * np.pi, 400)
        triax.calibrate_mag(np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)]))
    with pytest.raises(ValueError, match="cannot open"):
        triax.read("/nonexistent.csv")
    with pytest.raises(ValueError, match="method bogus"):
        triax.calibrate_mag(np.zeros((10, 3)), method="bogus")


def test_results_are_classes_also_read_by_key(six_position):
    rec = triax.read(six_position)
    intervals = triax.static_intervals(rec.accel, rec.rate, gyro=rec.gyro)
    first = intervals[0]
    assert isinstance(first, triax.StaticInterval)
    assert first.samples == first.end - first.begin and first.mean.shape == (3,)
    # As the dicts of earlier versions: by key, and a key it lacks is a KeyError.
    assert first["samples"] == first.samples and (first["mean"] == first.mean).all()
    with pytest.raises(KeyError):
        first["nonesuch"]
    with pytest.raises(KeyError):
        first["__class__"]
    y = np.random.default_rng(4).normal(scale=0.01, size=(20_000, 3))
    curve = triax.allan(y, 100.0)
    assert isinstance(curve, triax.AllanDeviation) and isinstance(curve.parameters[1], triax.NoiseFit)
    assert len(curve.tau) == len(curve.m) == len(curve.pairs) == len(curve.adev[2])
    assert curve["parameters"][0]["random_walk"]["present"] == curve.parameters[0].random_walk.present
    for term in ("quantization", "random_walk", "bias_instability", "rate_random_walk", "rate_ramp"):
        assert isinstance(getattr(curve.parameters[0], term), triax.NoiseParameter)


def test_the_gil_is_released_during_long_fits():
    """No timing in what passes: with thread switches all but off, the main thread runs before
    the fit returns only if the fit lets go of the GIL, so no attempt can see it while the GIL
    is held. Where the machine is busy, the main thread may not be given a core before the fit
    is done: that attempt shows nothing, and the next is made (a fit holding the GIL fails all)."""
    rng = np.random.default_rng(2)
    d = rng.normal(size=(1_000_000, 3))
    mag = 40 * d / np.linalg.norm(d, axis=1, keepdims=True) + [100, -20, 5]

    def main_thread_ran_during_the_fit():
        entered = threading.Event()
        returned = []

        def fit():
            entered.set()
            triax.calibrate_mag(mag, method="merayo")
            returned.append(True)

        worker = threading.Thread(target=fit)
        worker.start()
        entered.wait()  # woken at once, but running only once the worker lets go of the GIL
        during = not returned
        worker.join()
        assert returned
        return during

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        assert any(main_thread_ran_during_the_fit() for _ in range(5))
    finally:
        sys.setswitchinterval(interval)


def test_allan_white_noise():
    y = np.random.default_rng(3).normal(scale=0.01, size=(200_000, 3))
    out = triax.allan(y, 100.0)
    assert len(out.adev) == 3
    with pytest.raises(ValueError, match="needs the sample rate: a time column or rate=HZ"):
        triax.allan(y, 0.0)
    n = out.parameters[0].random_walk
    assert n.present and n.ci95[0] <= 0.001 <= n.ci95[1]
    axis = out.parameters[0]
    assert abs(axis.conventional.white_noise / 0.001 - 1) < 0.05
    assert axis.filtered_to_s == 0 and axis.goodness_of_fit.unexplained == []


def test_imu_matches_the_cli(tmp):
    rec_path, cal_path = os.path.join(tmp, "imu.csv"), os.path.join(tmp, "imu.json")
    run("simulate", "imu", "--seed", "2", "-o", rec_path)
    run("calibrate", "imu", rec_path, "-o", cal_path)
    rec = triax.read(rec_path)
    out = triax.calibrate_imu(rec.accel, rec.gyro, rec.rate, mag=rec.mag)
    for sensor, key in (("accelerometer", "accel"), ("gyroscope", "gyro"), ("magnetometer", "mag")):
        A, b = cli_calibration(rec_path, sensor, cal_path)
        np.testing.assert_allclose(getattr(out, key).A, A, rtol=0, atol=1e-9)
        np.testing.assert_allclose(getattr(out, key).b, b, rtol=0, atol=1e-9 * max(1.0, np.abs(b).max()))
    assert out.poses >= 36 and abs(out.dip_deg - 62.0) < 0.1
    # The gyroscope's misfit over the turns, before and after its fit, as the CLI wrote it.
    with open(cal_path) as f:
        written = json.load(f)
    misfit = written["gyroscope"]["statistics"]["turn_misfit_rad"]
    before, after = out.gyro.turn_misfit_rad
    assert (before, after) == pytest.approx((misfit["before"], misfit["after"]), rel=1e-12)
    assert after < before
    assert out.accel.turn_misfit_rad is None

    # A magnetometer at a fifth of the rate, apart: as `calibrate imu FILE --mag MAG`.
    n = rec.accel.shape[0]
    t = np.arange(n) / rec.rate
    acc_gyr_path, mag_path = os.path.join(tmp, "accgyr.csv"), os.path.join(tmp, "mag5.csv")
    np.savetxt(acc_gyr_path, np.column_stack([t, rec.accel, rec.gyro]), delimiter=",",
               header="t,ax,ay,az,gx,gy,gz", comments="", fmt="%.17g")
    np.savetxt(mag_path, np.column_stack([t[::5], rec.mag[::5]]), delimiter=",", header="t,mx,my,mz",
               comments="", fmt="%.17g")
    run("calibrate", "imu", acc_gyr_path, "--mag", mag_path, "-o", os.path.join(tmp, "apart.json"))
    apart = triax.calibrate_imu(rec.accel, rec.gyro, rec.rate, mag=rec.mag[::5], mag_rate=rec.rate / 5)
    A, b = cli_calibration(acc_gyr_path, "magnetometer", os.path.join(tmp, "apart.json"))
    np.testing.assert_allclose(apart.mag.A, A, rtol=0, atol=1e-9)
    np.testing.assert_allclose(apart.mag.b, b, rtol=0, atol=1e-9 * max(1.0, np.abs(b).max()))
    assert apart.mag.quality.samples_seen == rec.mag[::5].shape[0]
    with pytest.raises(ValueError, match="mag_rate"):
        triax.calibrate_imu(rec.accel, rec.gyro, rec.rate, mag=rec.mag, mag_rate=-1)
    with pytest.raises(ValueError, match="still poses"):
        triax.calibrate_imu(rec.accel[:4000], rec.gyro[:4000], rec.rate)


LOGS = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "logs")


def test_flight_logs_are_read_as_the_cli_reads_them(tmp):
    path = os.path.join(LOGS, "sample_log_small.ulg")
    info = triax.inspect(path)
    assert info["format"] == "ULog v1"
    names = [s["name"] for s in info["streams"]]
    assert "sensor_combined[0]" in names and len(info["parameters"]) == 980
    with pytest.warns(UserWarning, match="dropped data once"):
        rec = triax.read(path)
    assert rec.accel.shape == (1298, 3) and rec.gyro.shape == (1298, 3)
    np.testing.assert_allclose(rec.accel.mean(axis=0), [-0.017123, -0.166935, -9.621495], atol=6e-7)
    assert rec.t[0] == pytest.approx(20.326716)
    with pytest.warns(UserWarning):
        accel = triax.read(path, stream="sensor_accel", instance=1)
    assert accel.temperature.shape == (6,) and accel.gyro is None
    out = os.path.join(tmp, "sc.csv")
    run("convert", path, "-o", out)
    assert np.array_equal(triax.read(out).gyro, rec.gyro)
    with pytest.raises(ValueError, match=r"no stream sensor_accel\[5\]"):
        triax.read(os.path.join(LOGS, "robologs_test.ulg"), stream="sensor_accel[5]")
    dataflash = triax.inspect(os.path.join(LOGS, "backend_log_80k.bin"))
    assert [s["name"] for s in dataflash["streams"]] == ["IMU[0]", "IMU[1]", "ISB_GYR[0]", "MAG[0]", "MAG[1]"]
    assert "81918" in dataflash["warnings"][0]
    # ROS 2: a rosbag2 folder and an MCAP file of the same Razor messages read alike.
    bag = triax.read(os.path.join(LOGS, "sparkfun_razor_ros2"), stream="/imu/data_raw")
    mcap = triax.read(os.path.join(LOGS, "sparkfun_razor_uncompressed.mcap"), stream="/imu/data_raw")
    assert bag.accel.shape == (2144, 3) and np.array_equal(bag.accel, mcap.accel) and np.array_equal(bag.t, mcap.t)
    temperature = triax.read(os.path.join(LOGS, "inorbit_hardcoded_mag_temp"), stream="/my_temperature")
    assert temperature.temperature.shape == (17,) and temperature.accel is None


def test_thermal_matches_the_cli(tmp):
    rec_path, cal_path = os.path.join(tmp, "warm.csv"), os.path.join(tmp, "thermal.json")
    run("simulate", "thermal", "--seed", "6", "--rate", "50", "--duration", "900", "-o", rec_path)
    run("calibrate", "thermal", rec_path, "-o", cal_path)
    with open(cal_path) as f:
        cli = json.load(f)["thermal"]
    rec = triax.read(rec_path)
    out = triax.calibrate_thermal(rec.temperature, rec.rate, acc=rec.accel, gyro=rec.gyro)
    assert out.mag is None
    for key, name in (("accel", "accelerometer"), ("gyro", "gyroscope")):
        t = getattr(out, key)
        assert t.order == cli[name]["order"]
        assert t.T_ref == pytest.approx(cli[name]["T_ref"], rel=1e-12)
        np.testing.assert_allclose(t.coefficients, cli[name]["coefficients"], rtol=1e-9, atol=1e-15)
        change = t.bias_change(np.array([t.T_min, t.T_ref, t.T_max]))
        assert change.shape == (3, 3)
        np.testing.assert_allclose(change[1], 0, atol=1e-15)
    assert not out.accel.constant_is_bias and out.gyro.constant_is_bias
    with pytest.raises(ValueError, match="expected at least 10 deg C"):
        triax.calibrate_thermal(np.full(len(rec.temperature), 25.0), rec.rate, gyro=rec.gyro)
    with pytest.raises(ValueError, match="temperature: 3 values"):
        triax.calibrate_thermal([1, 2, 3], rec.rate, gyro=rec.gyro)
