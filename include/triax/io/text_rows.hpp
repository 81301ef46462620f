// Rows of a text recording that arrive one line at a time (a serial port, a pipe, a file
// still being written), for live calibration. The format is learnt from the first line
// that names the sensor's columns: a header, or a row of numbers (named as inspect_text
// names them: "x y z" for 3 fields, "t x y z" for 4, else by the columns option). Then each line
// gives the sensor's x, y, z (and the time, where asked for), or is passed over with the reason: nothing is fatal,
// since a live stream has garbled lines (a board reset mid-line, its banner, its header again). Values are parsed as
// the file reader parses them (fast_float), so a saved stream read back gives the same doubles.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "triax/core/per_sensor.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

struct TextRowOptions {
  std::string name;                      // the stream's name, for the messages
  std::string columns;                   // explicit column spec, as LoadOptions::columns
  Sensor sensor = Sensor::magnetometer;  // required; gets generic x, y, z columns
  std::vector<Sensor> also{};            // required besides (the IMU's gyroscope)
  // Take the time column too, where the format has one (rows whose time does not increase
  // are passed over, as the file reader refuses them), with the stamps' largest value.
  bool time = false;
  double time_limit = 0;  // > 0: a stamp beyond +-this is passed over
  // The fields' delimiter, where known (--format); else each line learning the format finds it.
  std::optional<Delimiter> delimiter{};

  // A finite time_limit >= 0; `also` without the sensor or a sensor twice.
  Status validate() const;
};

enum class LineOutcome {
  row,          // row() and row_fields() hold the sensor's values
  format,       // a header: the format is learnt from it
  passed_over,  // reason() says why (blank lines and comments are passed over silently)
};

// A delimiter's name: csv (commas), semicolon, tsv (tabs), whitespace, or auto (nullopt:
// found from the line); an Error for anything else ("json: expected auto, csv, ...").
Expected<std::optional<Delimiter>> delimiter_from_format(std::string_view format);

class TextRowReader {
 public:
  // `options` valid (TextRowOptions::validate).
  explicit TextRowReader(TextRowOptions options);

  // One line, without its '\n' (a '\r' before it is ignored).
  LineOutcome feed(std::string_view line);

  bool has_format() const { return columns_.has_value(); }
  const TextFormat& format() const { return format_; }
  const Eigen::Vector3d& row() const { return row_[options_.sensor]; }
  const Eigen::Vector3d& row(Sensor s) const { return row_[s]; }
  // The row's time, in the stream's unit (with TextRowOptions::time, where the format has a
  // time column).
  bool has_time() const { return time_column_ >= 0; }
  double time() const { return time_; }
  // The fields taken, as received (views into the line given to feed): the time first where
  // taken, then x, y, z of each sensor; and their names as triax reads them back ("t", "mx", ...).
  const std::vector<std::string_view>& row_fields() const { return row_fields_; }
  std::vector<std::string> field_names() const;
  // Why the last line was passed over: "line 12: found 2 fields, expected 10".
  const std::string& reason() const { return reason_.message; }
  // The same as an error, with the options it mentions (a front end names them its own way).
  const Error& why() const { return reason_; }

  std::uint64_t lines() const { return lines_; }
  std::uint64_t rows() const { return rows_; }
  // Lines with content that gave no row: garbled, a banner, the header again (blank lines
  // and comments are not counted).
  std::uint64_t passed_over() const { return passed_over_; }

 private:
  LineOutcome pass_over(const Error& reason);
  LineOutcome pass_over(std::string reason) { return pass_over(Error{std::move(reason)}); }
  LineOutcome learn(std::string_view line);
  LineOutcome take_row(std::string_view line);

  TextRowOptions options_;
  TextFormat format_;
  std::vector<Sensor> sensors_;  // the sensor, then `also`
  // The fields taken (the time first where taken, then x, y, z of each), once the format is known.
  std::optional<std::vector<int>> columns_;
  int time_column_ = -1;  // the time's field, where taken
  std::string header_;    // the header line, to know it when it comes again
  // A header without the sensor's columns: the rows under it are not headerless x, y, z.
  struct RejectedHeader {
    std::uint64_t line;
    std::size_t fields;
    Delimiter delimiter;
    Error reason;
  };
  std::optional<RejectedHeader> rejected_;
  PerSensor<Eigen::Vector3d> row_;
  double time_ = 0.0;
  std::optional<double> last_time_;  // of the last row taken
  std::vector<std::string_view> row_fields_;
  Error reason_;
  std::uint64_t lines_ = 0;
  std::uint64_t rows_ = 0;
  std::uint64_t passed_over_ = 0;
};

}  // namespace triax::io
