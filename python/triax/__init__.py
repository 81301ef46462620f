"""triax: calibrate accelerometers, gyroscopes and magnetometers without extra equipment.

Convention: x_hat = A (x_m - b). Arrays are (N, 3), float32 or float64, C or Fortran order;
float64 C-order arrays are read in place by calibrate_mag and Calibration.apply (the calls that
assemble a recording from several arrays copy them once). Errors are ValueError with the CLI's
messages.

    import numpy as np, triax
    rec = triax.read("tumble.csv")
    cal = triax.calibrate_mag(rec.mag)
    h = cal.apply(rec.mag)
    print(cal.A, cal.b, cal.norm_rms_after)
"""
from ._triax import (CONVENTION, AllanDeviation, Calibration, ConventionalNoise, GoodnessOfFit, ImuCalibration,
                     MagnetometerQuality, NoiseFit, NoiseParameter, Recording, StaticInterval, ThermalCalibration,
                     ThermalFit, __version__, allan, calibrate_accel, calibrate_gyro, calibrate_imu, calibrate_mag,
                     calibrate_thermal, inspect, read, run_command, static_intervals)

__all__ = ["CONVENTION", "AllanDeviation", "Calibration", "ConventionalNoise", "GoodnessOfFit", "ImuCalibration",
           "MagnetometerQuality", "NoiseFit", "NoiseParameter", "Recording", "StaticInterval", "ThermalCalibration",
           "ThermalFit", "__version__", "allan", "calibrate_accel", "calibrate_gyro", "calibrate_imu",
           "calibrate_mag", "calibrate_thermal", "inspect", "read", "run_command", "static_intervals"]
