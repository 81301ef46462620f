// What `triax live` shows while it runs. On a terminal, a compact view redrawn in place:
// the samples, the coverage map of the 80 direction cells (the field's directions, or the
// still poses' gravity), the current fit and its figures, what is still lacking and where to turn next. Elsewhere (a
// pipe, a log), a plain line now and then.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/mag_determination.hpp"
#include "triax/quality/coverage.hpp"

namespace triax::cli {

struct LiveState {
  std::string source;
  std::uint64_t samples = 0;
  std::uint64_t passed_over = 0;
  std::string last_passed_over;  // the reason for the last line passed over
  double seconds = 0.0;          // since the start
  // What the sphere holds so far: the magnetometer's field directions, or the accelerometer's
  // still poses; `coverage_line` says it in words above the map.
  Coverage coverage;
  std::string coverage_line;
  std::string cloud_of;                         // what the cloud's points are, for the page
  std::optional<Expected<CalibrationRun>> run;  // the latest whole fit, or why it failed
  // The latest fit's figures, label and value (the page's table, the view's lines), and in
  // one short phrase (the plain progress line).
  std::vector<std::pair<std::string, std::string>> figures;
  std::string summary;
  std::optional<Determination> judgement;
  // What to do next before there is a judgement (where the sphere is empty, or to hold still).
  std::string first_advice;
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
