// The report as one self-contained HTML file: the vendored uPlot and the report's own
// script and style inlined, the data as embedded JSON. Works offline.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace triax::cli {

std::string html_page(const nlohmann::json& data);

// The vendored plotting library's name and version, for the record.
std::string plotting_library();

}  // namespace triax::cli
