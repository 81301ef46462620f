// Inputs shared by the benchmarks, made once per process.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>

namespace triax::bench {

// A 10-column IMU CSV (t, accel, gyro, mag) with `rows` rows of a worst-case tumble,
// written once to the temp directory; returns its path.
const std::string& imu_csv(int rows);
// The magnetometer samples of the same tumble.
const Eigen::Matrix3Xd& tumble_mag(int rows);
// The accelerometer and the magnetometer of a tumble simulated with both (the same motion).
const std::pair<Eigen::Matrix3Xd, Eigen::Matrix3Xd>& tumble_accel_mag(int rows);

}  // namespace triax::bench
