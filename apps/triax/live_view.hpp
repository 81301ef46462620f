// What `triax live` shows while it runs. On a terminal, a compact view redrawn in place:
// the samples, the coverage map of the 80 direction cells, the current fit and its
// figures, what is still lacking and where to turn next. Elsewhere (a pipe, a log), a
// plain line now and then.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/fit/mag_determination.hpp"
#include "triax/quality/coverage.hpp"

namespace triax::cli {

struct LiveState {
  std::string source;
  std::uint64_t samples = 0;
  std::uint64_t passed_over = 0;
  std::string last_passed_over;    // the reason for the last line passed over
  double seconds = 0.0;            // since the start
  Coverage coverage;               // the directions seen so far (by the running fit)
  std::optional<Calibration> fit;  // the latest whole fit, when it calibrates
  std::string fit_error;           // else why not (empty before the first fit)
  std::optional<Determination> judgement;
  Eigen::Matrix3Xd cloud;  // directions of a share of the samples, under the latest fit (for --serve)
};

// The state as the served page reads it: the figures, the 9 x 36 coverage map, the cloud.
std::string live_state_json(const LiveState& state);

// The coverage as a map: elevation from +90 (top) to -90 (bottom) against azimuth, '#'
// where a cell holds samples, '.' where it is empty.
std::vector<std::string> coverage_map(const Coverage& coverage);

class LiveView {
 public:
  LiveView(std::FILE* out, bool terminal) : out_(out), terminal_(terminal) {}
  // Whether show would draw now: on a terminal every 100 ms, plainly every 5 s, and
  // whenever `judged` brings a new determination.
  bool due(bool judged) const;
  void show(const LiveState& state, bool judged);
  // Leaves the terminal as it was (the view stays above the final summary).
  void close();

 private:
  std::vector<std::string> lines(const LiveState& state) const;

  std::FILE* out_;
  bool terminal_;
  int drawn_ = 0;  // lines of the view on the screen
  std::chrono::steady_clock::time_point last_{};
  std::string last_plain_;
};

}  // namespace triax::cli
