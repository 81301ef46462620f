// Shared test utilities: temporary files and simulated data with known truth.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "triax/core/error.hpp"
#include "triax/io/recording.hpp"
#include "triax/sim/random.hpp"

namespace triax::test {

// A fresh directory under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& contents) const;

 private:
  std::filesystem::path path_;
};

std::string read_text(const std::string& path);

// Points on the ellipsoid x = A_inv * (H * unit) + b, directions uniform on the sphere,
// plus Gaussian noise per axis.
Eigen::Matrix3Xd ellipsoid_points(sim::Random& rng, int n, const Eigen::Matrix3d& A_inv, const Eigen::Vector3d& b,
                                  double H, double noise);

// Rotation-invariant comparison: largest element of |A1^T A1 - A2^T A2|.
double metric_error(const Eigen::Matrix3d& A1, const Eigen::Matrix3d& A2);

// Runs a command line, returns its exit status; stdout and stderr go to `output`.
int run(const std::string& command, std::string* output = nullptr);

// The built command line (tests/CMakeLists.txt names it).
inline const std::string kTriax = TRIAX_BINARY;

// The small flight logs of tests/data/logs (their README gives each one's facts).
inline const std::string kLogs = std::string(TRIAX_TEST_DATA) + "/logs/";

// The first n rows of a recording: its time stamps and each sensor it has.
io::Recording first_rows(const io::Recording& rec, std::size_t n);

// Whether `error` mentions `option` with `value`: how a test checks what a library error asks
// the caller to set, rather than its wording.
bool mentions(const Error& error, std::string_view option, std::string_view value = {});

}  // namespace triax::test
