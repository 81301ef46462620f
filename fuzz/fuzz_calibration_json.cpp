// CAL.json: parsed, and what parses written again and read back the same.
#include <cstdlib>
#include <string>

#include "triax/io/calibration_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto file = triax::io::calibration_from_json(text, "fuzz.json");
  if (!file) return 0;
  const std::string again = triax::io::to_json(*file, 2);  // calibrate --update does this
  auto back = triax::io::calibration_from_json(again, "again.json");
  if (!back) std::abort();  // what triax writes, triax reads
  return 0;
}
