// The compressions log containers use for their chunks (ROS 1 bags: bz2, lz4; MCAP and
// rosbag2: zstd, lz4): a compressed block into a buffer of the size its container states,
// grown with what actually decompresses, never to a size a damaged header only claims.
// Internal header.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace triax::io::detail {

enum class Compression { bz2, lz4_frame, zstd };

// By a container's name for it ("bz2", "lz4", "zstd"); nothing for a name not known.
std::optional<Compression> compression_named(std::string_view name);

// `in` decompressed into `out`: true when it gives exactly `size` bytes.
bool decompress(Compression c, std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out);

// The CRC-32 (IEEE 802.3, as zlib and MCAP compute it) of `bytes`.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

}  // namespace triax::io::detail
