#include "live_view.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "triax/model/sphere_grid.hpp"

namespace triax::cli {

std::vector<std::string> coverage_map(const Coverage& coverage) {
  const auto& grid = model::SphereGrid::instance();
  constexpr int kRows = 9, kColumns = 36;
  std::vector<std::string> map;
  for (int r = 0; r < kRows; ++r) {
    const double elevation = M_PI / 2 - (r + 0.5) * M_PI / kRows;
    std::string row = fmt::format("{:>+4.0f} ", elevation * 180 / M_PI);
    for (int c = 0; c < kColumns; ++c) {
      const double azimuth = (c + 0.5) * 2 * M_PI / kColumns;
      const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                              std::sin(elevation));
      row += coverage.counts[static_cast<std::size_t>(grid.cell(d))] > 0 ? '#' : '.';
    }
    map.push_back(row);
  }
  return map;
}

std::vector<std::string> LiveView::lines(const LiveState& s) const {
  std::vector<std::string> out;
  out.push_back(fmt::format(
      "triax live: {}, {:.0f} s, {} samples{}", s.source, s.seconds, s.samples,
      s.passed_over > 0 ? fmt::format(", {} line{} passed over", s.passed_over, s.passed_over == 1 ? "" : "s") : ""));
  out.push_back(s.coverage_line);
  for (auto& row : coverage_map(s.coverage)) out.push_back("  " + row);
  if (s.run && *s.run) {
    std::string line;
    for (const auto& [label, value] : s.figures) {
      const std::string item = label + " " + value;
      if (!line.empty() && line.size() + item.size() > 100) {
        out.push_back(line);
        line.clear();
      }
      line += (line.empty() ? "" : ", ") + item;
    }
    if (!line.empty()) out.push_back(line);
  } else if (s.run) {
    out.push_back("no fit yet: " + cli_words(s.run->error()));
  } else {
    out.push_back("no fit yet");
  }
  if (s.judgement) {
    if (s.judgement->determined) {
      out.push_back("determined");
    } else {
      for (const auto& l : s.judgement->lacking) out.push_back("not yet: " + cli_words(l));
    }
    if (!s.judgement->advice.empty()) out.push_back("next: " + s.judgement->advice);
  } else if (!s.first_advice.empty()) {
    out.push_back("next: " + s.first_advice);
  }
  return out;
}

bool LiveView::due(bool judged) const {
  const auto since = std::chrono::steady_clock::now() - last_;
  return judged || since >= (terminal_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000));
}

void LiveView::show(const LiveState& s, bool judged) {
  if (!due(judged)) return;
  const auto now = std::chrono::steady_clock::now();
  if (terminal_) {
    last_ = now;
    std::string text;
    if (drawn_ > 0) text += fmt::format("\033[{}F", drawn_);  // back to the view's first line
    const auto view = lines(s);
    for (const auto& l : view) text += "\033[2K" + l + "\n";
    text += "\033[J";  // a shorter view than the last: clear what remains below
    drawn_ = static_cast<int>(view.size());
    std::fputs(text.c_str(), out_);
    std::fflush(out_);
    return;
  }
  std::string line = fmt::format("live: {} samples, coverage {}/80 cells", s.samples, s.coverage.covered_cells);
  if (!s.summary.empty()) line += ", " + s.summary;
  if (s.judgement) {
    line += s.judgement->determined
                ? ", determined"
                : fmt::format(", not yet: {}",
                              s.judgement->lacking.empty() ? std::string() : cli_words(s.judgement->lacking.front()));
    if (!s.judgement->determined && !s.judgement->advice.empty()) line += "; next: " + s.judgement->advice;
  }
  if (line == last_plain_ && now - last_ < std::chrono::seconds(5)) return;
  last_ = now;
  last_plain_ = line;
  fmt::print(out_, "{}\n", line);
  std::fflush(out_);
}

void LiveView::close() { drawn_ = 0; }

std::string live_state_json(const LiveState& s) {
  nlohmann::json j;
  j["source"] = s.source;
  j["samples"] = s.samples;
  j["passed_over"] = s.passed_over;
  j["seconds"] = s.seconds;
  j["coverage"] = s.coverage.share;
  j["covered_cells"] = s.coverage.covered_cells;
  j["map"] = coverage_map(s.coverage);
  for (auto& row : j["map"]) row = row.get<std::string>().substr(5);  // without the elevation's label
  j["judged"] = s.judgement.has_value();
  j["determined"] = s.judgement && s.judgement->determined;
  j["lacking"] = nlohmann::json::array();
  if (s.judgement) {
    for (const auto& l : s.judgement->lacking) j["lacking"].push_back(cli_words(l));
  }
  j["advice"] = s.judgement ? s.judgement->advice : s.first_advice;
  j["fit_error"] = s.run && !*s.run ? cli_words(s.run->error()) : std::string();
  j["coverage_line"] = s.coverage_line;
  j["cloud_of"] = s.cloud_of;
  nlohmann::json figures = nlohmann::json::array();
  for (const auto& [label, value] : s.figures) figures.push_back({label, value});
  j["figures"] = std::move(figures);
  nlohmann::json cloud = nlohmann::json::array();
  for (Eigen::Index i = 0; i < s.cloud.cols(); ++i) {
    // Three decimals are a pixel's worth.
    cloud.push_back({std::round(s.cloud(0, i) * 1000) / 1000, std::round(s.cloud(1, i) * 1000) / 1000,
                     std::round(s.cloud(2, i) * 1000) / 1000});
  }
  j["cloud"] = std::move(cloud);
  return j.dump();
}

}  // namespace triax::cli
