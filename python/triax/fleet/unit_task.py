"""One unit's calibration on a worker: `triax calibrate SENSOR FILE` in process, the same code
as the executable, so the same CAL.json to the last bit."""
from __future__ import annotations

import os
import shutil
import tempfile

SENSORS = ("mag", "accel", "gyro", "imu", "thermal")


def calibrate_unit(unit: str, path: str, sensor: str, flags: list[str]) -> dict:
    """Runs the calibration and returns what a record needs: exit status, the CAL.json text
    (None when it failed), and what the command printed. A library error is an exit status
    and a message, never an exception; a crash of the process is Dask's to retry elsewhere."""
    import triax  # on the worker

    folder = tempfile.mkdtemp(prefix="triax-fleet-")
    try:
        out = os.path.join(folder, "CAL.json")
        status, printed, messages = triax.run_command(["calibrate", sensor, path, "-o", out, *flags])
        cal = None
        if status == 0 and os.path.isfile(out):
            with open(out, encoding="utf-8") as f:
                cal = f.read()
        return {"unit": unit, "exit_status": status, "cal": cal, "stdout": printed, "stderr": messages}
    finally:
        shutil.rmtree(folder, ignore_errors=True)
