#include "test_helpers.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace triax::test {

TempDir::TempDir() {
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() / ("triax-test-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::write(const std::string& name, const std::string& contents) const {
  const std::string p = file(name);
  std::ofstream(p, std::ios::binary) << contents;
  return p;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Eigen::Matrix3Xd ellipsoid_points(sim::Random& rng, int n, const Eigen::Matrix3d& A_inv, const Eigen::Vector3d& b,
                                  double H, double noise) {
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = A_inv * (H * rng.unit_vector()) + b + rng.normal3(noise);
  return x;
}

double metric_error(const Eigen::Matrix3d& A1, const Eigen::Matrix3d& A2) {
  return (A1.transpose() * A1 - A2.transpose() * A2).cwiseAbs().maxCoeff();
}

int run(const std::string& command, std::string* output) {
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) text.append(buffer, n);
  const int status = ::pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool mentions(const Error& error, std::string_view option, std::string_view value) {
  for (const OptionMention& m : error.mentions) {
    if (m.option == option && m.value == value && error.message.find(m.text) != std::string::npos) return true;
  }
  return false;
}

io::Recording first_rows(const io::Recording& rec, std::size_t n) {
  io::Recording out;
  out.path = rec.path;
  out.rate_hz = rec.rate_hz;
  out.t_ns.assign(rec.t_ns.begin(), rec.t_ns.begin() + static_cast<std::ptrdiff_t>(n));
  for (Sensor s : kAllSensors) {
    if (rec.has(s)) out.sensors[s] = rec[s].leftCols(static_cast<Eigen::Index>(n));
  }
  return out;
}

}  // namespace triax::test
