// The ULog reader: inspection, then every stream it found, read whole. A stream must give
// the samples inspection counted, finite, with stamps that increase.
#include <cmath>
#include <cstdlib>

#include "input_file.hpp"
#include "triax/io/ulog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = triax::fuzz::write_input(data, size, ".ulg");
  auto contents = triax::io::inspect_ulog(path);
  if (!contents) return 0;
  for (const auto& stream : contents->streams) {
    std::size_t rows = 0;
    std::int64_t last = 0;
    auto s = triax::io::read_ulog(path, stream, [&](const triax::io::LogBlock& b) {
      for (std::size_t i = 0; i < b.t_ns.size(); ++i) {
        if (rows + i > 0 && !(b.t_ns[i] > last)) std::abort();
        last = b.t_ns[i];
      }
      for (const auto* x : b.sensors) {
        if (x && (x->cols() != static_cast<Eigen::Index>(b.t_ns.size()) || !x->allFinite())) std::abort();
      }
      rows += b.t_ns.size();
    });
    if (!s || rows != stream.count) std::abort();
  }
  return 0;
}
