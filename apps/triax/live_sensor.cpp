#include "live_sensor.hpp"

#include "calibration_summary.hpp"

namespace triax::cli {

LiveResult single_sensor_result(CalibrationRun run, const std::string& input, const std::string& raw_unit,
                                Determination judgement) {
  Calibration& cal = run.calibration;
  cal.options["input"] = input;
  cal.input_unit = raw_unit;
  cal.options["method_requested"] = "auto";
  LiveResult result;
  result.file[cal.sensor] = cal;
  result.recording.paths[cal.sensor] = input;
  result.judgement = std::move(judgement);
  result.print_summary = [run = std::move(run), input] { print_calibration_summary(run, input); };
  return result;
}

}  // namespace triax::cli
