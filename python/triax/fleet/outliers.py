"""The fleet's statistics: per sensor and parameter the median and a robust spread over the
calibrated units, and the units whose parameters lie beyond a robust z of the rest."""
from __future__ import annotations

import math
from typing import Any

from .table import PARAMETERS

# Fewer calibrated units than this give no spread to judge by: none is called an outlier.
MIN_UNITS = 5
MAD_TO_SIGMA = 1.482602218505602  # 1 / Phi^-1(3/4): the MAD of a normal sample is 0.6745 sigma
MEAN_ABS_TO_SIGMA = 1.2533141373155001  # sqrt(pi / 2)


def _median(values: list[float]) -> float:
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def robust_spread(values: list[float], median: float) -> float:
    """1.4826 x the median absolute deviation; when over half the units agree exactly (the MAD
    is 0), the scaled mean absolute deviation; 0 when every unit has the same value."""
    deviations = [abs(v - median) for v in values]
    mad = _median(deviations)
    if mad > 0:
        return MAD_TO_SIGMA * mad
    return MEAN_ABS_TO_SIGMA * sum(deviations) / len(deviations)


def fleet_statistics(rows: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, float]]]:
    """{sensor: {parameter: {median, spread, units}}} over the rows that were calibrated."""
    stats: dict[str, dict[str, dict[str, float]]] = {}
    calibrated = [r for r in rows if r["status"] != "failed"]
    for sensor in sorted({r["sensor"] for r in calibrated}):
        mine = [r for r in calibrated if r["sensor"] == sensor]
        per: dict[str, dict[str, float]] = {}
        for p in PARAMETERS:
            values = [float(r[p]) for r in mine if r.get(p) is not None and math.isfinite(float(r[p]))]
            if not values:
                continue
            median = _median(values)
            per[p] = {"median": median, "spread": robust_spread(values, median), "units": len(values)}
        stats[sensor] = per
    return stats


def mark_outliers(rows: list[dict[str, Any]], stats: dict, z_limit: float) -> None:
    """Sets each row's outlier and outlier_reason ("b_x z = +13.2; A_00 z = -6.1", largest first)."""
    for r in rows:
        r["outlier"] = False
        r["outlier_reason"] = ""
        per = stats.get(r["sensor"], {})
        if r["status"] == "failed":
            continue
        beyond = []
        for p, s in per.items():
            if s["units"] < MIN_UNITS or s["spread"] <= 0 or r.get(p) is None:
                continue
            z = (float(r[p]) - s["median"]) / s["spread"]
            if abs(z) > z_limit:
                beyond.append((abs(z), f"{p} z = {z:+.1f}"))
        if beyond:
            r["outlier"] = True
            r["outlier_reason"] = "; ".join(text for _, text in sorted(beyond, reverse=True))
