#include "triax/fit/imu_determination.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

namespace triax {
namespace {

// The relative rate error about axis k.
double rate_error_about(const Calibration& g, const Eigen::Matrix3d& A_inv, int k) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) sum += std::pow((*g.A_std)(i, j) * A_inv(j, k), 2);
  }
  return std::sqrt(sum);
}

}  // namespace

int worst_rate_axis(const Calibration& gyroscope) {
  if (!gyroscope.A_std) return 0;
  const Eigen::Matrix3d A_inv = gyroscope.A.inverse();
  int worst = 0;
  for (int k = 1; k < 3; ++k) {
    if (rate_error_about(gyroscope, A_inv, k) > rate_error_about(gyroscope, A_inv, worst)) worst = k;
  }
  return worst;
}

double predicted_rate_error(const Calibration& gyroscope) {
  if (!gyroscope.A_std) return std::numeric_limits<double>::infinity();
  return rate_error_about(gyroscope, gyroscope.A.inverse(), worst_rate_axis(gyroscope));
}

Determination judge_imu_determination(const Expected<ImuCalibration>& imu, const std::vector<Eigen::Vector3d>& means,
                                      const FitHistory& history, const DeterminationLimits& limits) {
  const Expected<CalibrationRun> accel =
      imu ? Expected<CalibrationRun>(CalibrationRun{imu->accelerometer, std::nullopt, ""})
          : Expected<CalibrationRun>(imu.error());
  Determination d = judge_accel_determination(accel, means, history, limits);
  if (!imu) return d;
  const Calibration& gyro = imu->gyroscope;
  const double rate = predicted_rate_error(gyro);
  if (!(rate <= limits.rate_error)) {
    const char axis = static_cast<char>('x' + worst_rate_axis(gyro));
    d.lacking.push_back(
        Error{gyro.A_std ? fmt::format("predicted rate error {:.3g} % about the gyroscope's {} axis, above {:.3g} %",
                                       100 * rate, axis, 100 * limits.rate_error)
                         : std::string("the gyroscope has no standard errors (too few turns for them)")});
    // A face still missing comes first: the turn to it serves the gyroscope too.
    if (d.advice.rfind("rest it still with ", 0) != 0) {
      d.advice = fmt::format("turn it about its {} axis to a new pose, and rest it still there", axis);
    }
  }
  d.determined = d.lacking.empty();
  if (d.determined) d.advice.clear();
  return d;
}

}  // namespace triax
