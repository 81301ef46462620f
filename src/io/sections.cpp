#include "triax/io/sections.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "triax/io/text_table.hpp"

namespace triax::io {
namespace {

std::vector<std::string> split(const std::string& line, Delimiter d) {
  std::vector<std::string> out;
  if (d == Delimiter::whitespace) {
    std::istringstream in(line);
    for (std::string field; in >> field;) out.push_back(field);
    return out;
  }
  const char c = d == Delimiter::comma ? ',' : d == Delimiter::semicolon ? ';' : '\t';
  std::string field;
  for (char ch : line) {
    if (ch == c) {
      out.push_back(field);
      field.clear();
    } else {
      field.push_back(ch);
    }
  }
  out.push_back(field);
  return out;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '"')) s.pop_back();
  std::size_t start = 0;
  while (start < s.size() && (s[start] == ' ' || s[start] == '"')) ++start;
  return s.substr(start);
}

}  // namespace

Expected<std::vector<Section>> read_sections_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{fmt::format("{}: cannot open the section list", path)};
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("{}: not JSON: {}", path, e.what())};
  }
  if (!j.is_object()) return Error{fmt::format("{}: expected an object of sections, {{name: {{start, end}}}}", path)};
  std::vector<Section> out;
  for (const auto& [name, range] : j.items()) {
    if (!range.is_object() || !range.contains("start") || !range.contains("end") ||
        !range["start"].is_number_unsigned() || !range["end"].is_number_unsigned()) {
      return Error{
          fmt::format("{}: section \"{}\": expected {{\"start\": ROW, \"end\": ROW}} with rows >= 0", path, name)};
    }
    Section s{name, range["start"].get<std::size_t>(), range["end"].get<std::size_t>()};
    if (s.end <= s.begin) {
      return Error{fmt::format("{}: section \"{}\" ends (row {}) where or before it starts (row {})", path, name, s.end,
                               s.begin)};
    }
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const Section& a, const Section& b) { return a.begin < b.begin; });
  return out;
}

Expected<std::vector<Section>> sections_from_label_column(const std::string& path, const std::string& column,
                                                          std::size_t rows) {
  auto format = inspect_text(path);
  if (!format) return format.error();
  if (!format->has_header) return Error{fmt::format("{}: no header, so no column named \"{}\"", path, column)};
  const auto it = std::find(format->names.begin(), format->names.end(), column);
  if (it == format->names.end()) {
    return Error{
        fmt::format("{}: no column named \"{}\" (the header has {})", path, column, fmt::join(format->names, ", "))};
  }
  const auto index = static_cast<std::size_t>(it - format->names.begin());
  std::ifstream in(path);
  if (!in) return Error{fmt::format("{}: cannot open", path)};
  std::string line;
  std::size_t line_no = 0;
  while (line_no < format->header_line && std::getline(in, line)) ++line_no;
  std::vector<Section> out;
  std::size_t row = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (trimmed(line).empty() || line[0] == '#') continue;
    const auto fields = split(line, format->delimiter);
    if (index >= fields.size()) {
      return Error{
          fmt::format("{}:{}: {} fields, no \"{}\" (field {})", path, line_no, fields.size(), column, index + 1)};
    }
    const std::string label = trimmed(fields[index]);
    if (out.empty() || out.back().name != label) out.push_back({label, row, row});
    out.back().end = ++row;
  }
  if (row != rows) {
    return Error{fmt::format("{}: the \"{}\" column labels {} rows, the recording has {}", path, column, row, rows)};
  }
  return out;
}

}  // namespace triax::io
