#include "triax/io/rosbag.hpp"

#include <bzlib.h>
#include <gtest/gtest.h>
#include <lz4frame.h>

#include <cstring>
#include <map>

#include "log_test_helpers.hpp"
#include "test_helpers.hpp"
#include "triax/fit/mag_calibrator.hpp"

namespace triax::io {
namespace {

using log_test::expect_mean;
using log_test::read_means;
using log_test::stream_named;

using test::kLogs;

// The facts of ../shared/data/logs/README.md (counts and stamps as rosbag reads them).
TEST(Rosbag, PhidgetsBagHasTheFactsOfItsReadme) {
  const std::string path = kLogs + "phidgets_imu_upside_down.bag";
  ASSERT_TRUE(is_rosbag(path));
  auto c = inspect_rosbag(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_TRUE(c->warnings.empty());
  const LogStream& imu = stream_named(*c, "/imu/data_raw");
  EXPECT_EQ(imu.count, 13964u);
  EXPECT_EQ(imu.first_ns, 1360242236211312933);
  EXPECT_EQ(imu.last_ns, 1360242292450791812);
  EXPECT_NEAR(imu.rate_hz, 250.0, 0.01);
  const auto m = read_means(path, imu);
  expect_mean(m.mean[Sensor::accelerometer], {-0.171874, -0.088937, -9.876403});
  expect_mean(m.mean[Sensor::gyroscope], {0.000917, 0.000147, 0.060192});
  // Every second magnetometer message is NaN: skipped and counted, not fatal.
  const LogStream& mag = stream_named(*c, "/imu/mag");
  EXPECT_EQ(mag.count, 6974u);
  EXPECT_EQ(mag.skipped, 6990u);
  expect_mean(read_means(path, mag).mean[Sensor::magnetometer], {4.577151e-06, 1.963257e-05, 3.703930e-05}, 1e-5);
}

TEST(Rosbag, RazorMagnetometerOfUnitVectorsIsRefusedForCalibration) {
  const std::string path = kLogs + "sparkfun_razor.bag";
  auto c = inspect_rosbag(path);
  ASSERT_TRUE(c) << c.error().message;
  const LogStream& imu = stream_named(*c, "/imu/data_raw");
  EXPECT_EQ(imu.count, 2144u);
  EXPECT_EQ(imu.first_ns, 1352907614798383951);
  EXPECT_EQ(imu.last_ns, 1352907645844156026);
  expect_mean(read_means(path, imu).mean[Sensor::accelerometer], {-1.789007, 3.324044, 4.867078});
  const LogStream& mag = stream_named(*c, "/imu/mag");
  expect_mean(read_means(path, mag).mean[Sensor::magnetometer], {1.881704e-05, -3.168949e-05, -6.528387e-05}, 1e-5);
  MagCalibrator calibrator(MagCalibratorOptions{});
  ASSERT_TRUE(read_rosbag(path, mag, [&](const LogBlock& b) { calibrator.add(*b.sensors[Sensor::magnetometer]); }));
  auto cal = calibrator.finish();
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("every one of the 2144 magnetometer samples has the norm 0.0001"),
            std::string::npos)
      << cal.error().message;
}

// The bag's records: (header fields, data), each behind its uint32 length.
struct BagRecord {
  std::map<std::string, std::string> header;
  std::string data;
};

std::uint32_t u32(const std::string& s, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

std::string le32(std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }

std::vector<BagRecord> records_of(const std::string& bytes, std::size_t pos) {
  std::vector<BagRecord> out;
  while (pos + 4 <= bytes.size()) {
    BagRecord r;
    const std::uint32_t hl = u32(bytes, pos);
    std::size_t h = pos + 4;
    while (h < pos + 4 + hl) {
      const std::uint32_t fl = u32(bytes, h);
      const std::string field = bytes.substr(h + 4, fl);
      r.header[field.substr(0, field.find('='))] = field.substr(field.find('=') + 1);
      h += 4 + fl;
    }
    const std::uint32_t dl = u32(bytes, pos + 4 + hl);
    r.data = bytes.substr(pos + 8 + hl, dl);
    pos += 8 + hl + dl;
    out.push_back(std::move(r));
  }
  return out;
}

std::string bytes_of(const BagRecord& r) {
  std::string header;
  for (const auto& [k, v] : r.header) {
    const std::string field = k + "=" + v;
    header += le32(static_cast<std::uint32_t>(field.size())) + field;
  }
  return le32(static_cast<std::uint32_t>(header.size())) + header + le32(static_cast<std::uint32_t>(r.data.size())) +
         r.data;
}

// The Razor bag rewritten with its chunks as `rosbag record --lz4` (LZ4 frames) or uncompressed
// writes them, and with one chunk damaged: the same samples, or those of the others and a warning.
TEST(Rosbag, Lz4UncompressedAndDamagedChunks) {
  test::TempDir dir;
  const std::string original = test::read_text(kLogs + "sparkfun_razor.bag");
  const auto records = records_of(original, 13);
  auto whole = inspect_rosbag(kLogs + "sparkfun_razor.bag");
  ASSERT_TRUE(whole);
  const std::size_t all = stream_named(*whole, "/imu/data_raw").count;
  for (const std::string compression : {"lz4", "none", "damaged"}) {
    std::string out = original.substr(0, 13);
    bool first_chunk = true;
    for (BagRecord r : records) {
      if (r.header["op"] == std::string(1, '\x05')) {
        const std::uint32_t size = u32(r.header["size"], 0);
        std::string plain(size, '\0');
        unsigned int got = size;
        ASSERT_EQ(BZ2_bzBuffToBuffDecompress(plain.data(), &got, r.data.data(),
                                             static_cast<unsigned int>(r.data.size()), 0, 0),
                  BZ_OK);
        if (compression == "lz4") {
          std::string frame(LZ4F_compressFrameBound(plain.size(), nullptr), '\0');
          const std::size_t n = LZ4F_compressFrame(frame.data(), frame.size(), plain.data(), plain.size(), nullptr);
          ASSERT_FALSE(LZ4F_isError(n));
          r.data = frame.substr(0, n);
          r.header["compression"] = "lz4";
        } else if (compression == "none") {
          r.data = plain;
          r.header["compression"] = "none";
        } else if (first_chunk) {
          for (std::size_t i = 100; i < 200; ++i) r.data[i] = '\x5a';
        }
        first_chunk = false;
      }
      out += bytes_of(r);
    }
    const std::string path = dir.write(compression + ".bag", out);
    auto c = inspect_rosbag(path);
    ASSERT_TRUE(c) << c.error().message;
    const std::size_t n = stream_named(*c, "/imu/data_raw").count;
    if (compression == "damaged") {
      EXPECT_GT(n, 0u);
      EXPECT_LT(n, all);
      ASSERT_EQ(c->warnings.size(), 1u);
      EXPECT_NE(c->warnings[0].find("a bz2 chunk that does not decompress"), std::string::npos) << c->warnings[0];
    } else {
      EXPECT_EQ(n, all) << compression;
      EXPECT_TRUE(c->warnings.empty()) << compression;
      expect_mean(read_means(path, stream_named(*c, "/imu/data_raw")).mean[Sensor::accelerometer],
                  {-1.789007, 3.324044, 4.867078});
    }
  }
}

// A bag cut short is read up to the cut.
TEST(Rosbag, ABagCutShortIsReadUpToTheCut) {
  test::TempDir dir;
  const std::string full = test::read_text(kLogs + "phidgets_imu_upside_down.bag");
  const std::string path = dir.write("cut.bag", full.substr(0, full.size() / 2));
  auto c = inspect_rosbag(path);
  ASSERT_TRUE(c) << c.error().message;
  const std::size_t n = stream_named(*c, "/imu/data_raw").count;
  EXPECT_GT(n, 4000u);
  EXPECT_LT(n, 13964u);
  ASSERT_FALSE(c->warnings.empty());
  EXPECT_NE(c->warnings.back().find("the bag ends within a record"), std::string::npos) << c->warnings.back();
  EXPECT_FALSE(is_rosbag(dir.write("a.csv", "t,x,y,z\n")));
}

// A chunk header may claim any size: the buffer grows with what decompresses, and a chunk whose
// data end first is skipped with a warning (not 2 GB allocated on the header's word).
TEST(Rosbag, AChunkClaimingMoreThanItHoldsIsSkipped) {
  test::TempDir dir;
  std::string plain(1000, 'x');
  std::string packed(2000, '\0');
  unsigned int n = static_cast<unsigned int>(packed.size());
  ASSERT_EQ(BZ2_bzBuffToBuffCompress(packed.data(), &n, plain.data(), static_cast<unsigned int>(plain.size()), 9, 0, 0),
            BZ_OK);
  BagRecord chunk;
  chunk.header["op"] = std::string(1, '\x05');
  chunk.header["compression"] = "bz2";
  chunk.header["size"] = le32(2'000'000'000u);
  chunk.data = packed.substr(0, n);
  const std::string path = dir.write("liar.bag", std::string("#ROSBAG V2.0\n") + bytes_of(chunk));
  auto c = inspect_rosbag(path);
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find(":13: a bz2 chunk that does not decompress to its 2000000000 bytes"), std::string::npos)
      << c->warnings[0];
}

}  // namespace
}  // namespace triax::io
