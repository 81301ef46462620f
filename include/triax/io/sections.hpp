// Named row ranges of a recording: the sections an annotation gives (imucal's section
// list, or a label column whose runs of one value name the rows they cover).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"

namespace triax::io {

struct Section {
  std::string name;
  std::size_t begin = 0;  // first row, 0-based among the data rows
  std::size_t end = 0;    // one past the last
};

// `{"x_p": {"start": 0, "end": 1028}, ...}`: rows, 0-based, end exclusive; sorted by start.
Expected<std::vector<Section>> read_sections_json(const std::string& path);

// The runs of one label in the text column `column` (by its header name), in row order; a
// label that comes back after another is a section again. `rows`: the data rows the numeric
// reader found, which the labels must match.
Expected<std::vector<Section>> sections_from_label_column(const std::string& path, const std::string& column,
                                                          std::size_t rows);

}  // namespace triax::io
