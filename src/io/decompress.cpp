#include "decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <array>

namespace triax::io::detail {

std::optional<Compression> compression_named(std::string_view name) {
  if (name == "bz2") return Compression::bz2;
  if (name == "lz4") return Compression::lz4_frame;
  if (name == "zstd") return Compression::zstd;
  return std::nullopt;
}

namespace {

// Grows `out` towards `size` (doubling from 64 KiB) while `done` bytes are written: false
// once it holds `size` bytes and all are written.
bool grow(std::vector<std::uint8_t>& out, std::size_t done, std::size_t size) {
  out.resize(std::min(size, std::max<std::size_t>(2 * out.size(), 1u << 16)));
  return out.size() > done;
}

bool bz2(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out) {
  bz_stream z{};
  if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) return false;
  z.next_in = const_cast<char*>(reinterpret_cast<const char*>(in.data()));
  z.avail_in = static_cast<unsigned int>(in.size());
  std::size_t done = 0;
  int rc = BZ_OK;
  while (rc == BZ_OK && grow(out, done, size)) {
    z.next_out = reinterpret_cast<char*>(out.data() + done);
    z.avail_out = static_cast<unsigned int>(out.size() - done);
    rc = BZ2_bzDecompress(&z);
    const std::size_t before = done;
    done = out.size() - z.avail_out;
    if (rc == BZ_OK && done == before && z.avail_in == 0) break;  // the input ran out first
  }
  BZ2_bzDecompressEnd(&z);
  return rc == BZ_STREAM_END && done == size;
}

bool lz4_frame(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out) {
  LZ4F_dctx* context = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) return false;
  std::size_t read = 0, done = 0, hint = 1;
  while (hint != 0 && read < in.size() && grow(out, done, size)) {
    std::size_t produced = out.size() - done, consumed = in.size() - read;
    hint = LZ4F_decompress(context, out.data() + done, &produced, in.data() + read, &consumed, nullptr);
    if (LZ4F_isError(hint)) break;
    done += produced;
    read += consumed;
  }
  LZ4F_freeDecompressionContext(context);
  return !LZ4F_isError(hint) && hint == 0 && done == size;
}

bool zstd(std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out) {
  ZSTD_DStream* z = ZSTD_createDStream();
  if (!z) return false;
  ZSTD_inBuffer input{in.data(), in.size(), 0};
  std::size_t done = 0, hint = 1;
  while (hint != 0 && grow(out, done, size)) {
    ZSTD_outBuffer output{out.data(), out.size(), done};
    hint = ZSTD_decompressStream(z, &output, &input);
    if (ZSTD_isError(hint)) break;
    const bool stuck = output.pos == done && input.pos == input.size;
    done = output.pos;
    if (stuck) break;  // the input ran out first
  }
  ZSTD_freeDStream(z);
  return !ZSTD_isError(hint) && hint == 0 && done == size && input.pos == input.size;
}

}  // namespace

bool decompress(Compression c, std::span<const std::uint8_t> in, std::size_t size, std::vector<std::uint8_t>& out) {
  out.clear();
  if (size == 0) return true;  // an empty chunk holds no records, whatever its bytes
  switch (c) {
    case Compression::bz2:
      return bz2(in, size, out);
    case Compression::lz4_frame:
      return lz4_frame(in, size, out);
    case Compression::zstd:
      return zstd(in, size, out);
  }
  return false;
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

}  // namespace triax::io::detail
