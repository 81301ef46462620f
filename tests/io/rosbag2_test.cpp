#include "triax/io/rosbag2.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <zstd.h>

#include <filesystem>

#include "log_test_helpers.hpp"
#include "test_helpers.hpp"

namespace triax::io {
namespace {

namespace fs = std::filesystem;
using log_test::read_means;
using log_test::samples_named;
using log_test::stream_named;

using test::kLogs;
const std::string kRazor = kLogs + "sparkfun_razor_ros2";
const std::string kRazorDb = kRazor + "/sparkfun_razor_ros2_0.db3";

// The facts of ../shared/data/logs/README.md: a bag rosbag2 wrote, whose header stamps are
// zero, so the samples are at the bag's receive times.
TEST(Rosbag2, InorbitBagHasTheFactsOfItsReadme) {
  const std::string path = kLogs + "inorbit_hardcoded_mag_temp";
  ASSERT_TRUE(is_rosbag2(path));
  auto c = inspect_rosbag2(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_TRUE(c->warnings.empty());
  EXPECT_EQ(c->format, "rosbag2 (sqlite3, metadata version 5)");
  const LogStream& mag = stream_named(*c, "/my_magnetic_field");
  EXPECT_EQ(mag.count, 17u);
  EXPECT_EQ(mag.first_ns, 1734119100085674077);
  EXPECT_EQ(mag.last_ns, 1734119116085530704);
  const auto m = read_means(path, mag);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(m.mean[Sensor::magnetometer][k], (Eigen::Vector3d{-0.6725582, -0.7723937, 1.612948})[k], 6e-7);
  const LogStream& temperature = stream_named(*c, "/my_temperature");
  EXPECT_TRUE(temperature.temperature);
  EXPECT_TRUE(temperature.sensors.empty());
  EXPECT_EQ(temperature.count, 17u);
  EXPECT_EQ(temperature.first_ns, 1734119100178277395);
  EXPECT_EQ(temperature.last_ns, 1734119116091535093);
  EXPECT_NEAR(read_means(path, temperature).temperature, 24.924618, 6e-6);
}

// The converted Razor bag: the samples of the ROS 1 bag it was made from, to the last bit,
// read from the folder or from its .db3 alone.
TEST(Rosbag2, RazorBagHasTheSamplesOfTheRos1Bag) {
  for (const std::string& path : {kRazor, kRazorDb}) {
    ASSERT_TRUE(is_rosbag2(path));
    for (const std::string topic : {"/imu/data_raw", "/imu/mag"}) {
      const auto got = samples_named(path, topic);
      EXPECT_EQ(got.t_ns.size(), 2144u);
      EXPECT_TRUE(got == samples_named(kLogs + "sparkfun_razor.bag", topic)) << path << " " << topic;
    }
  }
  EXPECT_EQ(log_format(kRazor), LogFormat::rosbag2);
}

void exec(sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
}

// A copy of the Razor database changed by `sql` (and zstd-compressing its blobs with
// `compress`).
void copy_db(const std::string& to, const std::string& sql, bool compress = false) {
  fs::copy_file(kRazorDb, to, fs::copy_options::overwrite_existing);
  fs::permissions(to, fs::perms::owner_write, fs::perm_options::add);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(to.c_str(), &db), SQLITE_OK);
  if (!sql.empty()) exec(db, sql);
  if (compress) {
    sqlite3_stmt* read = nullptr;
    sqlite3_stmt* write = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT id, data FROM messages", -1, &read, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_prepare_v2(db, "UPDATE messages SET data = ? WHERE id = ?", -1, &write, nullptr), SQLITE_OK);
    std::vector<std::pair<std::int64_t, std::string>> rows;
    while (sqlite3_step(read) == SQLITE_ROW) {
      const auto* blob = static_cast<const char*>(sqlite3_column_blob(read, 1));
      rows.emplace_back(sqlite3_column_int64(read, 0),
                        std::string(blob, static_cast<std::size_t>(sqlite3_column_bytes(read, 1))));
    }
    exec(db, "BEGIN");
    for (auto& [id, plain] : rows) {
      std::string packed(ZSTD_compressBound(plain.size()), '\0');
      packed.resize(ZSTD_compress(packed.data(), packed.size(), plain.data(), plain.size(), 3));
      sqlite3_bind_blob(write, 1, packed.data(), static_cast<int>(packed.size()), SQLITE_TRANSIENT);
      sqlite3_bind_int64(write, 2, id);
      ASSERT_EQ(sqlite3_step(write), SQLITE_DONE);
      sqlite3_reset(write);
    }
    exec(db, "COMMIT");
    sqlite3_finalize(read);
    sqlite3_finalize(write);
  }
  sqlite3_close(db);
}

std::string metadata(const std::string& mode, const std::vector<std::string>& files) {
  std::string out =
      "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
      "  compression_format: \"" +
      std::string(mode.empty() ? "" : "zstd") + "\"\n  compression_mode: \"" + mode + "\"\n  relative_file_paths:\n";
  for (const auto& f : files) out += "    - " + f + "\n";
  return out;
}

// What rosbag2 also writes: a bag split in two files, one compressed message by message, one
// compressed as a whole; and a recording never closed, without its metadata.yaml. All give the
// Razor's samples.
TEST(Rosbag2, SplitCompressedAndUnclosedBags) {
  test::TempDir dir;
  const auto expected = samples_named(kRazor, "/imu/data_raw");
  const auto bag = [&](const std::string& name) {
    fs::create_directory(dir.file(name));
    return dir.file(name) + "/";
  };
  const std::string split = bag("split");
  copy_db(split + "b_0.db3", "DELETE FROM messages WHERE id > 2000");
  copy_db(split + "b_1.db3", "DELETE FROM messages WHERE id <= 2000");
  dir.write("split/metadata.yaml", metadata("", {"b_0.db3", "b_1.db3"}));

  const std::string message = bag("message");
  copy_db(message + "m_0.db3", "", true);
  dir.write("message/metadata.yaml", metadata("MESSAGE", {"m_0.db3"}));

  const std::string file = bag("file");
  {
    const std::string plain = test::read_text(kRazorDb);
    std::string packed(ZSTD_compressBound(plain.size()), '\0');
    packed.resize(ZSTD_compress(packed.data(), packed.size(), plain.data(), plain.size(), 3));
    dir.write("file/f_0.db3.zstd", packed);
    dir.write("file/metadata.yaml", metadata("FILE", {"f_0.db3.zstd"}));
  }
  // Numbered 2 then 10: taken by number, not by name.
  const std::string unclosed = bag("unclosed");
  copy_db(unclosed + "u_2.db3", "DELETE FROM messages WHERE id > 2000");
  copy_db(unclosed + "u_10.db3", "DELETE FROM messages WHERE id <= 2000");

  for (const std::string name : {"split", "message", "file", "unclosed"}) {
    const std::string path = dir.file(name);
    ASSERT_TRUE(is_rosbag2(path)) << name;
    auto c = inspect_rosbag2(path);
    ASSERT_TRUE(c) << name << ": " << c.error().message;
    EXPECT_EQ(c->warnings.size(), name == "unclosed" ? 1u : 0u) << name;
    if (name == "unclosed" && !c->warnings.empty()) {
      EXPECT_NE(c->warnings[0].find("no metadata.yaml"), std::string::npos) << c->warnings[0];
    }
    EXPECT_TRUE(log_test::read_samples(path, stream_named(*c, "/imu/data_raw")) == expected) << name;
  }
}

// A database with a damaged page is read up to the damage; one cut in half (its schema's
// pages lost) is refused with the reason; a metadata.yaml that is not YAML names its line and
// column.
TEST(Rosbag2, DamagedDatabaseAndMetadata) {
  test::TempDir dir;
  std::string bytes = test::read_text(kRazorDb);
  const std::string cut = dir.write("cut.db3", bytes.substr(0, bytes.size() / 2));
  ASSERT_TRUE(is_rosbag2(cut));
  auto refused = inspect_rosbag2(cut);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("cut.db3: a damaged or cut-short database"), std::string::npos)
      << refused.error().message;
  // The header of the middle page (4096 bytes a page) zeroed.
  const std::size_t page = 4096, middle = bytes.size() / page / 2 * page;
  std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(middle),
            bytes.begin() + static_cast<std::ptrdiff_t>(middle + 8), '\0');
  auto c = inspect_rosbag2(dir.write("damaged.db3", bytes));
  ASSERT_TRUE(c) << c.error().message;
  const std::size_t n = stream_named(*c, "/imu/data_raw").count;
  EXPECT_GT(n, 500u);
  EXPECT_LT(n, 2144u);
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find("damaged.db3: the database is damaged after"), std::string::npos) << c->warnings[0];
  fs::create_directory(dir.file("bad"));
  dir.write("bad/metadata.yaml", "rosbag2_bagfile_information:\n  version: [5\n");
  auto bad = inspect_rosbag2(dir.file("bad"));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad/metadata.yaml:"), std::string::npos) << bad.error().message;
  fs::create_directory(dir.file("other"));
  dir.write("other/metadata.yaml", "rosbag2_bagfile_information:\n  relative_file_paths: []\n");
  auto none = inspect_rosbag2(dir.file("other"));
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("expected relative_file_paths"), std::string::npos) << none.error().message;
  EXPECT_FALSE(is_rosbag2(dir.write("a.csv", "t,x,y,z\n")));
}

}  // namespace
}  // namespace triax::io
