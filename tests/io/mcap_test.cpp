#include "triax/io/mcap.hpp"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>

#include <cstring>

#include "log_test_helpers.hpp"
#include "test_helpers.hpp"

namespace triax::io {
namespace {

using log_test::expect_mean;
using log_test::read_means;
using log_test::samples_named;
using log_test::stream_named;

using test::kLogs;

// The facts of ../shared/data/logs/README.md, and the samples of the ROS 1 bag it was made
// from, to the last bit (header stamps, as there).
TEST(Mcap, PhidgetsZstdHasTheFactsOfItsReadmeAndTheSamplesOfItsBag) {
  const std::string path = kLogs + "phidgets_imu_upside_down_zstd.mcap";
  ASSERT_TRUE(is_mcap(path));
  auto c = inspect_mcap(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_TRUE(c->warnings.empty());
  const LogStream& imu = stream_named(*c, "/imu/data_raw");
  EXPECT_EQ(imu.count, 13964u);
  EXPECT_EQ(imu.first_ns, 1360242236211312933);
  EXPECT_EQ(imu.last_ns, 1360242292450791812);
  expect_mean(read_means(path, imu).mean[Sensor::accelerometer], {-0.171874, -0.088937, -9.876403});
  const LogStream& mag = stream_named(*c, "/imu/mag");
  EXPECT_EQ(mag.count, 6974u);
  EXPECT_EQ(mag.skipped, 6990u);
  // The rest of the README's means, through the bag's samples, to the last bit.
  for (const std::string topic : {"/imu/data_raw", "/imu/mag"}) {
    EXPECT_TRUE(samples_named(path, topic) == samples_named(kLogs + "phidgets_imu_upside_down.bag", topic)) << topic;
  }
}

TEST(Mcap, RazorUncompressedHasTheSamplesOfItsBag) {
  const std::string path = kLogs + "sparkfun_razor_uncompressed.mcap";
  for (const std::string topic : {"/imu/data_raw", "/imu/mag"}) {
    const auto got = samples_named(path, topic);
    EXPECT_EQ(got.t_ns.size(), 2144u);
    EXPECT_TRUE(got == samples_named(kLogs + "sparkfun_razor.bag", topic)) << topic;
  }
}

// An MCAP file's records (opcode, body) between its two magics, to rewrite it.
struct McapRecord {
  std::uint8_t op;
  std::string body;
};

template <class T>
T get(const std::string& s, std::size_t at) {
  T v;
  std::memcpy(&v, s.data() + at, sizeof(T));
  return v;
}
template <class T>
std::string put(T v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::vector<McapRecord> records_of(const std::string& file) {
  std::vector<McapRecord> out;
  std::size_t pos = 8;
  while (pos + 9 <= file.size() - 8) {
    const auto length = get<std::uint64_t>(file, pos + 1);
    out.push_back({static_cast<std::uint8_t>(file[pos]), file.substr(pos + 9, length)});
    pos += 9 + length;
  }
  return out;
}

// The records as a file, the footer's summary offsets moved to where the summary now starts.
std::string file_of(std::vector<McapRecord> records) {
  const std::string magic = "\x89MCAP0\r\n";
  std::size_t offset = magic.size(), summary = 0, summary_offsets = 0;
  bool past_data = false;
  for (const McapRecord& r : records) {
    if (past_data && summary == 0 && r.op != 0x02) summary = offset;
    if (r.op == 0x0E && summary_offsets == 0) summary_offsets = offset;
    if (r.op == 0x0F) past_data = true;
    offset += 9 + r.body.size();
  }
  std::string out = magic;
  for (McapRecord& r : records) {
    if (r.op == 0x02)
      r.body = put<std::uint64_t>(summary) + put<std::uint64_t>(summary_offsets) + put<std::uint32_t>(0);
    out += std::string(1, static_cast<char>(r.op)) + put<std::uint64_t>(r.body.size()) + r.body;
  }
  return out + magic;
}

// A chunk's body with its records compressed as `compression` says ("", "zstd", "lz4").
std::string chunk_of(const std::string& times, const std::string& plain, std::uint32_t crc,
                     const std::string& compression) {
  std::string packed = plain;
  if (compression == "zstd") {
    packed.resize(ZSTD_compressBound(plain.size()));
    packed.resize(ZSTD_compress(packed.data(), packed.size(), plain.data(), plain.size(), 3));
  } else if (compression == "lz4") {
    packed.resize(LZ4F_compressFrameBound(plain.size(), nullptr));
    packed.resize(LZ4F_compressFrame(packed.data(), packed.size(), plain.data(), plain.size(), nullptr));
  }
  return times + put<std::uint64_t>(plain.size()) + put<std::uint32_t>(crc) +
         put<std::uint32_t>(static_cast<std::uint32_t>(compression.size())) + compression +
         put<std::uint64_t>(packed.size()) + packed;
}

// The uncompressed Razor file rewritten as zstd and lz4 chunks gives the same samples; a byte
// changed in a chunk fails its CRC, and that chunk alone is skipped with the reason.
TEST(Mcap, ChunksZstdLz4AndOneFailingItsCrc) {
  test::TempDir dir;
  const std::string original_path = kLogs + "sparkfun_razor_uncompressed.mcap";
  const auto original = records_of(test::read_text(original_path));
  const auto expected = samples_named(original_path, "/imu/data_raw");
  for (const std::string variant : {"zstd", "lz4", "damaged"}) {
    auto records = original;
    bool first = true;
    for (McapRecord& r : records) {
      if (r.op != 0x06) continue;
      const std::string times = r.body.substr(0, 16);
      const auto crc = get<std::uint32_t>(r.body, 24);
      const std::size_t name = get<std::uint32_t>(r.body, 28);
      std::string plain = r.body.substr(32 + name + 8);
      if (variant == "damaged" && first) plain[plain.size() / 2] ^= 0x40;
      r.body = chunk_of(times, plain, crc, variant == "damaged" ? "" : variant);
      first = false;
    }
    const std::string path = dir.write(variant + ".mcap", file_of(records));
    auto c = inspect_mcap(path);
    ASSERT_TRUE(c) << c.error().message;
    const auto got = log_test::read_samples(path, stream_named(*c, "/imu/data_raw"));
    if (variant == "damaged") {
      ASSERT_EQ(c->warnings.size(), 1u);
      EXPECT_NE(c->warnings[0].find(":49: a chunk whose CRC does not match its records: skipped"), std::string::npos)
          << c->warnings[0];
      // The second chunk's messages, found through the summary's channels.
      EXPECT_GT(got.t_ns.size(), 50u);
      EXPECT_LT(got.t_ns.size(), expected.t_ns.size());
    } else {
      EXPECT_TRUE(c->warnings.empty()) << variant << ": " << c->warnings[0];
      EXPECT_TRUE(got == expected) << variant;
    }
  }
}

// A file cut short (a recorder that crashed: no summary, no footer) is read up to the cut.
TEST(Mcap, AFileCutShortIsReadUpToTheCut) {
  test::TempDir dir;
  const std::string full = test::read_text(kLogs + "phidgets_imu_upside_down_zstd.mcap");
  const std::string path = dir.write("cut.mcap", full.substr(0, full.size() / 2));
  ASSERT_TRUE(is_mcap(path));
  auto c = inspect_mcap(path);
  ASSERT_TRUE(c) << c.error().message;
  const std::size_t n = stream_named(*c, "/imu/data_raw").count;
  EXPECT_GT(n, 4000u);
  EXPECT_LT(n, 13964u);
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find(": a record (opcode 0x06) of "), std::string::npos) << c->warnings[0];
  EXPECT_NE(c->warnings[0].find(" are left: read up to there"), std::string::npos) << c->warnings[0];
  EXPECT_FALSE(is_mcap(dir.write("a.csv", "t,x,y,z\n")));
  auto not_mcap = read_mcap(dir.file("a.csv"), LogStream{}, {});
  ASSERT_FALSE(not_mcap);
  EXPECT_NE(not_mcap.error().message.find("not an MCAP file"), std::string::npos);
}

// A chunk may claim any uncompressed size: the buffer grows with what decompresses, and one
// that ends first is skipped with a warning (not 2 GB allocated on the header's word).
TEST(Mcap, AChunkClaimingMoreThanItHoldsIsSkipped) {
  test::TempDir dir;
  std::string body = chunk_of(std::string(16, '\0'), std::string(1000, 'x'), 0, "zstd");
  const std::size_t size_at = 16;
  const std::string claim = put<std::uint64_t>(2'000'000'000);
  body.replace(size_at, 8, claim);
  const std::string path = dir.write("liar.mcap", file_of({{0x06, body}}));
  auto c = inspect_mcap(path);
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find(":8: a zstd chunk that does not decompress to its 2000000000 bytes: skipped"),
            std::string::npos)
      << c->warnings[0];
}

}  // namespace
}  // namespace triax::io
