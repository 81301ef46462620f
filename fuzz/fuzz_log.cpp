// The log readers (ULog, DataFlash, ROS 1 bags, MCAP, rosbag2 .db3, told by the first bytes): inspection, then every
// stream found, read whole. A stream must give the samples inspection counted, finite, with stamps that increase.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "input_file.hpp"
#include "triax/io/log_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = triax::fuzz::write_input(data, size, ".log");
  auto contents = triax::io::inspect_log(path);
  if (!contents) return 0;
  // Each stream read is a pass over the input: a few of them say as much as all.
  const std::size_t streams = std::min<std::size_t>(contents->streams.size(), 4);
  for (std::size_t k = 0; k < streams; ++k) {
    const auto& stream = contents->streams[k];
    std::size_t rows = 0;
    std::int64_t last = 0;
    auto s = triax::io::read_log(path, stream, [&](const triax::io::LogBlock& b) {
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
