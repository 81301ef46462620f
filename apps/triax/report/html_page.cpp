#include "html_page.hpp"

#include <fmt/format.h>

#include "report_assets.hpp"

namespace triax::cli {
namespace {

std::string escape_html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// JSON inside <script>: "</" would end the element early.
std::string script_safe(std::string s) {
  for (std::size_t pos = 0; (pos = s.find("</", pos)) != std::string::npos; pos += 3) s.replace(pos, 2, "<\\/");
  return s;
}

}  // namespace

std::string plotting_library() { return fmt::format("uPlot {} (MIT)", assets::kUplotVersion); }

std::string html_page(const nlohmann::json& data) {
  const std::string input = data.value("input", std::string());
  std::string page;
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<title>triax report: " + escape_html(input) + "</title>\n<style>\n";
  page += assets::kUplotCss;
  page += "\n";
  page += assets::kReportCss;
  page += "\n</style>\n</head>\n<body>\n<header>\n<h1>triax calibration report</h1>\n";
  page += fmt::format(
      "<div class=\"meta\">{} &middot; {} samples at {:.6g} Hz &middot; made {} by triax {} with <code>{}</code> "
      "&middot; plots: {}</div>\n</header>\n",
      escape_html(input), data.value("samples", 0), data.value("rate_hz", 0.0),
      escape_html(data.value("created", std::string())), escape_html(data.value("version", std::string())),
      escape_html(data.value("command", std::string())), escape_html(plotting_library()));
  page += "<section><h2>Summary</h2><div id=\"summary\"></div></section>\n";
  page += "<section><h2>Parameters and standard errors</h2><div id=\"parameters\"></div></section>\n";
  page += "<section hidden><h2>IMU calibration: still poses and threshold sweep</h2><div id=\"imu\"></div></section>\n";
  page += "<section><h2>Methods compared (the paper's tables)</h2><div id=\"comparison\"></div></section>\n";
  page += "<h2 class=\"figures-title\">Figures</h2>\n<div id=\"figures\"></div>\n";
  page += "<script id=\"triax-data\" type=\"application/json\">" + script_safe(data.dump()) + "</script>\n";
  page += "<script>\n";
  page += assets::kUplotJs;
  page += "\n</script>\n<script>\n";
  page += assets::kReportJs;
  page += "\n</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace triax::cli
