"""Type stubs for triax (the pybind11 module triax._triax)."""
from typing import Any, Optional, Sequence

import numpy as np
import numpy.typing as npt

__version__: str
CONVENTION: str

ArrayN3 = npt.ArrayLike  # shape (N, 3)

class _ByKey:
    """Results are read by attribute; by key too (r["poses"]), as when they were dicts."""
    def __getitem__(self, key: str) -> Any: ...

class MagnetometerQuality(_ByKey):
    """How a magnetometer calibration was made and how far to trust it."""
    model: str
    model_reason: str
    loss: str
    loss_scale: float
    samples_seen: int
    thinned: int
    screened: int
    samples_fitted: int
    downweighted: int
    residual_sigma: float
    coverage: float
    covered_cells: int
    missing_regions: list[str]
    heading_error_deg: float
    heading_error_white_deg: float
    A_std_white: Optional[npt.NDArray[np.float64]]
    b_std_white: Optional[npt.NDArray[np.float64]]
    jackknife_blocks: int
    uncertainty_ratio: float
    residual_correlation_samples: float
    model_error_ratio: float
    uncertainty_reason: str

class Calibration:
    """One sensor's calibration: x_hat = A (x_m - b)."""
    @property
    def sensor(self) -> str: ...
    @property
    def A(self) -> npt.NDArray[np.float64]: ...
    @property
    def b(self) -> npt.NDArray[np.float64]: ...
    @property
    def A_std(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def b_std(self) -> Optional[npt.NDArray[np.float64]]: ...
    method: str
    reference: float
    reference_estimated: bool
    unit: str
    samples: int
    intervals: int
    centered: bool
    warnings: list[str]
    quality: MagnetometerQuality | None
    @property
    def norm_rms_before(self) -> float: ...
    @property
    def norm_rms_after(self) -> float: ...
    @property
    def turn_misfit_rad(self) -> tuple[float, float] | None: ...
    def apply(self, x: ArrayN3) -> npt.NDArray[np.float64]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(path: str, sensor: Optional[str] = None) -> "Calibration": ...

class ThermalCalibration:
    """A sensor's bias against temperature: bias(T) = sum_k c_k (clamp(T) - T_ref)^k."""
    @property
    def sensor(self) -> str: ...
    T_ref: float
    T_min: float
    T_max: float
    order: int
    order_reason: str
    @property
    def coefficients(self) -> list[list[float]]: ...
    @property
    def coefficients_std(self) -> list[list[float]]: ...
    constant_is_bias: bool
    @property
    def residual_rms(self) -> npt.NDArray[np.float64]: ...
    noise_inflation: float
    @property
    def hysteresis(self) -> Optional[npt.NDArray[np.float64]]: ...
    samples: int
    left_out: int
    warnings: list[str]
    def bias_change(self, T: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def to_json(self) -> str: ...

class StaticInterval(_ByKey):
    """A still interval [begin, end) of sample indices."""
    begin: int
    end: int
    samples: int
    mean: Optional[npt.NDArray[np.float64]]

class ImuCalibration(_ByKey):
    """All sensors from one multi-pose recording."""
    accel: Calibration
    gyro: Calibration
    mag: Optional[Calibration]
    threshold_factor: float
    poses: int
    dip_deg: Optional[float]
    warnings: list[str]

class ThermalFit(_ByKey):
    """Bias against temperature of each sensor asked for."""
    accel: Optional[ThermalCalibration]
    gyro: Optional[ThermalCalibration]
    mag: Optional[ThermalCalibration]
    still_samples: int
    moving_samples: int

class NoiseParameter(_ByKey):
    """One IEEE 952 noise term of one axis."""
    present: bool
    value: float
    ci95: tuple[float, float]
    region_s: tuple[float, float]

class ConventionalNoise(_ByKey):
    white_noise: Optional[float]
    bias_instability: Optional[float]
    bias_instability_tau_s: Optional[float]
    rate_random_walk: Optional[float]

class GoodnessOfFit(_ByKey):
    chi_square: float
    dof: float
    p_value: float
    unexplained: list[tuple[float, float]]

class NoiseFit(_ByKey):
    """One axis's noise terms, with the conventional figures."""
    conventional: ConventionalNoise
    filtered_to_s: float
    fit_region_s: tuple[float, float]
    goodness_of_fit: GoodnessOfFit
    quantization: NoiseParameter
    random_walk: NoiseParameter
    bias_instability: NoiseParameter
    rate_random_walk: NoiseParameter
    rate_ramp: NoiseParameter

class AllanDeviation(_ByKey):
    """The overlapping Allan deviation of each axis, with its noise terms."""
    tau: list[float]
    m: list[int]
    pairs: list[int]
    adev: list[npt.NDArray[np.float64]]
    parameters: list[NoiseFit]

class Recording:
    path: str
    rate: float
    @property
    def t(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def accel(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def gyro(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def mag(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def temperature(self) -> Optional[npt.NDArray[np.float64]]: ...

def read(path: str, columns: str = "", skip_lines: int = 0, rate: float = 0.0, time_unit: str = "s",
         stream: str = "", instance: int = -1) -> Recording: ...
def inspect(path: str) -> dict[str, Any]: ...
def static_intervals(acc: ArrayN3, rate: float, gyro: Optional[ArrayN3] = None, min_static: float = 1.0,
                     window: float = 0.5, threshold: float = 4.0) -> list[StaticInterval]: ...
def calibrate_accel(acc: ArrayN3, rate: float, method: str = "auto", gravity: float = 1.0, center: bool = True,
                    gyro: Optional[ArrayN3] = None, min_static: float = 1.0) -> Calibration: ...
def calibrate_gyro(gyro: ArrayN3, rate: float, acc: Optional[ArrayN3] = None, min_static: float = 1.0) -> Calibration: ...
def calibrate_mag(
    mag: ArrayN3, method: str = "auto", field: float = 0.0, center: bool = True, model: str = "auto", loss: str = "huber"
) -> Calibration: ...
def calibrate_imu(
    acc: ArrayN3,
    gyro: ArrayN3,
    rate: float,
    mag: ArrayN3 | None = None,
    gravity: float = 1.0,
    field: float = 0.0,
    init_static: float = 0.0,
    mag_rate: float = 0.0,
) -> ImuCalibration: ...
def calibrate_thermal(temperature: npt.ArrayLike, rate: float, acc: Optional[ArrayN3] = None,
                      gyro: Optional[ArrayN3] = None, mag: Optional[ArrayN3] = None, order: str = "auto",
                      reference_temperature: Optional[float] = None, min_static: float = 1.0) -> ThermalFit: ...
def allan(x: ArrayN3, rate: float, per_decade: int = 10, max_factor: int = 0) -> AllanDeviation: ...
def run_command(args: list[str]) -> tuple[int, str, str]: ...
