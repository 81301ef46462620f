// One sensor's side of `triax live`: what it keeps of the rows, the whole fit it runs beside
// the reading, how that fit is judged and shown, and the calibration written at the end (the
// one `triax calibrate` gives on the samples received). The reading loop (cmd_live.cpp) is
// the same for every sensor.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "calibrate_imu.hpp"
#include "export_step.hpp"
#include "live_view.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/mag_determination.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/text_rows.hpp"

namespace triax::cli {

// A whole fit come back, with the still intervals it found where it looks for them (kept
// when the fit itself fails: the poses so far are shown all the same).
struct LiveFit {
  Expected<CalibrationRun> run = Error{"no fit yet"};  // the IMU's: its accelerometer
  std::optional<StaticDetection> detection;
  std::optional<ImuCalibration> imu;  // the IMU's whole calibration, when it calibrates
};

// What the session writes at its end: CAL.json's sections, the recording an export reads
// the units from, the judgement, and what `calibrate` prints of it.
struct LiveResult {
  io::CalibrationFile file;
  ExportRecording recording;
  Determination judgement;
  std::function<void()> print_summary;
};

class LiveSensor {
 public:
  virtual ~LiveSensor() = default;
  virtual Sensor sensor() const = 0;
  // How the rows are read: the sensor's columns, and the time where it needs one.
  virtual io::TextRowOptions row_options(const std::string& columns) const = 0;
  // A row the reader took; an Error ends the session (a stream that cannot be calibrated).
  virtual Status add(const io::TextRowReader& rows) = 0;
  virtual std::size_t seen() const = 0;  // samples added
  // The whole fit on every sample so far, on a copy, beside the reading.
  virtual std::future<LiveFit> start_fit() = 0;
  // That fit come back: judged against the fits before it (then kept among them).
  virtual Determination judge(const LiveFit& fit) = 0;
  // The view's figures: coverage, the latest fit (`state.run`), the cloud where asked for.
  virtual void describe(LiveState& state, bool with_cloud) = 0;
  // The calibration on every sample, as `triax calibrate` gives it on `input` (the saved
  // samples, else the stream's name), with its options recorded, and its judgement.
  virtual Expected<LiveResult> finish(const std::string& input) = 0;
};

// One sensor's calibration as CAL.json holds it after `triax calibrate` (the input, its
// unit, the method asked for), and calibrate's summary of it.
LiveResult single_sensor_result(CalibrationRun run, const std::string& input, const std::string& raw_unit,
                                Determination judgement);

// The magnetometer: the trusted calibration (fit/mag_calibrator) fed as rows arrive,
// judged by fit/mag_determination; the same as `triax calibrate mag` at the end.
struct LiveMagSetup {
  std::string name;  // the stream's
  MagCalibratorOptions options;
  FitOptions fit;
  std::string field_source;  // where the field strength came from (empty: estimated)
  std::string raw_unit;      // --mag-raw-unit
  DeterminationLimits limits;
};
std::unique_ptr<LiveSensor> live_magnetometer(const LiveMagSetup& setup);

// The accelerometer: the still poses of every sample so far (fit/calibrate), judged by
// fit/accel_determination; the same as `triax calibrate accel` at the end. The rows need a
// time column (in `time_unit`) or `rate_hz`.
struct LiveAccelSetup {
  std::string name;  // the stream's
  CalibrateOptions calibrate;
  io::TimeUnit time_unit = io::TimeUnit::s;
  double rate_hz = 0.0;
  std::string raw_unit;  // --accel-raw-unit
  DeterminationLimits limits;
};
std::unique_ptr<LiveSensor> live_accelerometer(const LiveAccelSetup& setup);

// The IMU: the accelerometer's and the gyroscope's columns (and the time) of each row, every
// sample kept; calibrate_imu on a copy (fit/imu_calibration), judged by fit/imu_determination;
// the same as `triax calibrate imu` at the end. `request` as calibrate imu's, its input set at
// the end.
struct LiveImuSetup {
  std::string name;
  ImuRequest request;
  ImuOptions options;
  io::TimeUnit time_unit = io::TimeUnit::s;
  double rate_hz = 0.0;
  DeterminationLimits limits;
};
std::unique_ptr<LiveSensor> live_imu(const LiveImuSetup& setup);

}  // namespace triax::cli
