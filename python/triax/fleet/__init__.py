"""Fleet calibration on Dask: the same calibration per unit, on the cluster you have.

    import triax.fleet
    table = triax.fleet.calibrate("recordings/", "mag", results="out", method="li")
    print(table[["unit", "status", "b_x", "outlier"]])

Command line: python3 -m triax.fleet calibrate mag|accel|gyro|imu|thermal INPUTS -o RESULTS
[calibrate's flags] [--workers N | --scheduler ADDRESS]; python3 -m triax.fleet report RESULTS.
"""
from .inputs import FleetInputError, units_of
from .report import report
from .run import DEFAULT_OUTLIER_Z, Progress, calibrate, summary_counts

__all__ = ["DEFAULT_OUTLIER_Z", "FleetInputError", "Progress", "calibrate", "report", "summary_counts", "units_of"]
