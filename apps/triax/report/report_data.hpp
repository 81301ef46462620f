// What a calibration report shows, as the JSON the page's script draws from: the summary,
// the parameter table, the paper's clouds (Fig. 2), norm errors per method (Fig. 3) and
// RMS table, the time series with its still intervals, the magnetometer's coverage and
// the gyroscope's Allan deviation. Display arrays are decimated to `max_points`; every
// number in the tables comes from all samples.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace triax::cli {

struct ReportInput {
  const io::Recording* recording = nullptr;
  const io::Recording* magnetometer = nullptr;  // recorded apart, at its own rate; else in `recording`
  io::CalibrationFile calibrations;             // the sensors to show; a missing one is calibrated here
  PerSensor<std::string> failures;              // why a sensor could not be calibrated
  StaticOptions still;
  std::size_t max_points = 10000;
  std::string command;  // the exact command line
};

nlohmann::json report_data(const ReportInput& input);

}  // namespace triax::cli
