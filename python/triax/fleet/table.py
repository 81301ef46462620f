"""A unit's rows of fleet.csv, from its CAL.json and its record: one row per sensor calibrated."""
from __future__ import annotations

import json
from typing import Any, Optional

SENSOR_KEYS = {"accelerometer": "accel", "gyroscope": "gyro", "magnetometer": "mag"}
AXES = "xyz"
MAX_THERMAL_ORDER = 3

COLUMNS = (["unit", "sensor", "status", "reason"] + [f"b_{a}" for a in AXES] + [f"b_std_{a}" for a in AXES]
           + [f"A_{i}{j}" for i in range(3) for j in range(3)]
           + ["rms_before", "rms_after", "turn_misfit_before_rad", "turn_misfit_after_rad", "coverage",
              "heading_error_deg"]
           + ["T_ref", "T_min", "T_max", "order"]
           + [f"c{k}_{a}" for k in range(MAX_THERMAL_ORDER + 1) for a in AXES]
           + ["outlier", "outlier_reason", "input"])

# The columns a unit is compared with the fleet on: what the calibration estimates.
PARAMETERS = ([f"b_{a}" for a in AXES] + [f"A_{i}{j}" for i in range(3) for j in range(3)]
              + [f"c{k}_{a}" for k in range(MAX_THERMAL_ORDER + 1) for a in AXES])


def error_reason(stderr: str) -> str:
    """The command's error messages, without the "triax: error: " each starts with."""
    lines = [line[len("triax: error: "):] for line in stderr.splitlines() if line.startswith("triax: error: ")]
    return "; ".join(lines) if lines else (stderr.strip().splitlines() or ["no output"])[-1]


def _warnings(section: dict) -> list[str]:
    return [str(w) for w in section.get("warnings", [])]


def _calibration_row(section: dict, key: str) -> dict[str, Any]:
    row: dict[str, Any] = {}
    for k, a in enumerate(AXES):
        row[f"b_{a}"] = section["b"][k]
        if section.get("b_std"):
            row[f"b_std_{a}"] = section["b_std"][k]
    for i in range(3):
        for j in range(3):
            row[f"A_{i}{j}"] = section["A"][i][j]
    stats = section.get("statistics", {})
    # A gyroscope has no reference norm (its norm_rms_* are 0): its figure is the misfit over
    # the turns, where it was fitted from them; the rms columns stay empty.
    if key != "gyroscope":
        row["rms_before"] = stats.get("norm_rms_before")
        row["rms_after"] = stats.get("norm_rms_after")
    misfit = stats.get("turn_misfit_rad") or {}
    row["turn_misfit_before_rad"] = misfit.get("before")
    row["turn_misfit_after_rad"] = misfit.get("after")
    quality = section.get("quality", {})
    row["coverage"] = quality.get("coverage")
    row["heading_error_deg"] = quality.get("heading_error_deg")
    return row


def _thermal_row(section: dict) -> dict[str, Any]:
    row: dict[str, Any] = {"T_ref": section["T_ref"], "T_min": section["T_min"], "T_max": section["T_max"],
                           "order": section["order"]}
    for axis, coefficients in zip(AXES, section["coefficients"]):
        for k, c in enumerate(coefficients):
            row[f"c{k}_{axis}"] = c
    return row


def unit_rows(unit: str, path: str, sensor: str, exit_status: int, cal_text: Optional[str], stderr: str,
              failure: Optional[str] = None) -> list[dict[str, Any]]:
    """ok when calibrated without a warning, warn with one (the warnings are the reason), failed
    when the command refused the data (its message is the reason) or the worker never finished."""
    if failure is not None or exit_status != 0 or cal_text is None:
        reason = failure if failure is not None else error_reason(stderr)
        return [{"unit": unit, "sensor": sensor, "status": "failed", "reason": reason, "input": path}]
    cal = json.loads(cal_text)
    shared = _warnings(cal.get("imu", {}))
    rows = []
    sections = cal["thermal"].items() if sensor == "thermal" else cal.items()
    for key, section in sections:
        if key not in SENSOR_KEYS or not isinstance(section, dict):
            continue
        warnings = shared + _warnings(section)
        row = {"unit": unit, "sensor": SENSOR_KEYS[key], "status": "warn" if warnings else "ok",
               "reason": "; ".join(warnings), "input": path}
        row.update(_thermal_row(section) if sensor == "thermal" else _calibration_row(section, key))
        rows.append(row)
    if not rows:
        return [{"unit": unit, "sensor": sensor, "status": "failed", "reason": "the CAL.json holds no calibration",
                 "input": path}]
    return rows
