// Inputs shared by the benchmarks, made once per process.
#pragma once

#include <Eigen/Core>
#include <string>

namespace triax::bench {

// A 10-column IMU CSV (t, accel, gyro, mag) with `rows` rows of a worst-case tumble,
// written once to the temp directory; returns its path.
const std::string& imu_csv(int rows);
// The magnetometer samples of the same tumble.
const Eigen::Matrix3Xd& tumble_mag(int rows);

}  // namespace triax::bench
