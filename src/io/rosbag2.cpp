#include "triax/io/rosbag2.hpp"

#include <fmt/format.h>
#include <sqlite3.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "byte_source.hpp"
#include "decompress.hpp"
#include "ros_files.hpp"
#include "triax/io/mcap.hpp"

namespace triax::io {
namespace fs = std::filesystem;

namespace detail {
namespace {

constexpr std::array<std::uint8_t, 16> kSqliteMagic{'S', 'Q', 'L', 'i', 't', 'e', ' ', 'f',
                                                    'o', 'r', 'm', 'a', 't', ' ', '3', '\0'};

struct DatabaseCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StatementCloser {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Database = std::unique_ptr<sqlite3, DatabaseCloser>;
using Statement = std::unique_ptr<sqlite3_stmt, StatementCloser>;

// A URI for sqlite: read-only and immutable (no lock, no journal: a bag is read, never
// written, and may sit in a read-only folder), the path's URI characters escaped.
std::string read_only_uri(const std::string& path) {
  std::string uri = "file:";
  for (char c : fs::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      uri += fmt::format("%{:02X}", static_cast<unsigned char>(c));
    } else {
      uri += c;
    }
  }
  return uri + "?mode=ro&immutable=1";
}

Expected<Statement> prepare(sqlite3* db, const std::string& path, const char* sql) {
  sqlite3_stmt* s = nullptr;
  if (const int rc = sqlite3_prepare_v2(db, sql, -1, &s, nullptr); rc != SQLITE_OK) {
    sqlite3_finalize(s);
    // A file cut short loses pages its schema points to.
    const bool damaged = rc == SQLITE_CORRUPT || rc == SQLITE_NOTADB || rc == SQLITE_IOERR;
    return Error{fmt::format("{}: {} ({}: {})", path,
                             damaged ? "a damaged or cut-short database" : "not a rosbag2 database", sql,
                             sqlite3_errmsg(db))};
  }
  return Statement(s);
}

std::int64_t last_message_id(sqlite3* db) {
  sqlite3_stmt* s = nullptr;
  std::int64_t id = 0;
  if (sqlite3_prepare_v2(db, "SELECT max(id) FROM messages", -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW) {
    id = sqlite3_column_int64(s, 0);
  }
  sqlite3_finalize(s);
  return id;
}

}  // namespace

Status read_db3_file(const std::string& path, bool compressed_messages, RosTopics& topics,
                     std::vector<std::string>& warnings, const FileProgress& progress) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(read_only_uri(path).c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  Database db(raw);
  if (rc != SQLITE_OK) return Error{fmt::format("{}: cannot open as sqlite3: {}", path, sqlite3_errstr(rc))};
  auto topic_rows = prepare(db.get(), path, "SELECT id, name, type, serialization_format FROM topics");
  if (!topic_rows) return topic_rows.error();
  std::map<std::int64_t, int> handles;
  int step = SQLITE_ROW;
  while ((step = sqlite3_step(topic_rows->get())) == SQLITE_ROW) {
    const auto text = [&](int column) {
      const auto* t = sqlite3_column_text(topic_rows->get(), column);
      return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
    };
    // rosbag2 writes CDR; the ROS 1 bridge's bags are the only others seen.
    if (text(3) != "cdr") continue;
    handles.emplace(sqlite3_column_int64(topic_rows->get(), 0), topics.topic(text(1), text(2)));
  }
  if (step != SQLITE_DONE) {
    return Error{fmt::format("{}: cannot read its topics table: {}", path, sqlite3_errmsg(db.get()))};
  }
  const std::int64_t last_id = last_message_id(db.get());
  auto rows = prepare(db.get(), path, "SELECT id, topic_id, timestamp, data FROM messages");
  if (!rows) return rows.error();
  std::vector<std::uint8_t> decompressed;
  std::error_code size_error;
  const auto bytes = fs::file_size(path, size_error);
  const double file_size = size_error ? 0.0 : static_cast<double>(bytes);
  std::size_t read = 0;
  sqlite3_stmt* s = rows->get();
  while ((step = sqlite3_step(s)) == SQLITE_ROW) {
    ++read;
    if (read % 65536 == 0 && last_id > 0) {
      const double part = static_cast<double>(sqlite3_column_int64(s, 0)) / static_cast<double>(last_id);
      progress(static_cast<std::uint64_t>(std::clamp(part, 0.0, 1.0) * file_size));
    }
    auto handle = handles.find(sqlite3_column_int64(s, 1));
    if (handle == handles.end() || !topics.needed(handle->second)) continue;
    const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 3));
    std::span<const std::uint8_t> data(blob, static_cast<std::size_t>(sqlite3_column_bytes(s, 3)));
    if (compressed_messages) {
      const auto size = ZSTD_getFrameContentSize(data.data(), data.size());
      if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > (1u << 24) ||
          !decompress(Compression::zstd, data, static_cast<std::size_t>(size), decompressed)) {
        data = {};  // counted as a message that does not decode
      } else {
        data = std::span<const std::uint8_t>(decompressed.data(), static_cast<std::size_t>(size));
      }
    }
    topics.message(handle->second, RosEncoding::cdr, data, sqlite3_column_int64(s, 2));
  }
  if (step != SQLITE_DONE) {
    warnings.push_back(fmt::format("{}: the database is damaged after {} messages ({}): read up to there", path, read,
                                   sqlite3_errmsg(db.get())));
  }
  progress(static_cast<std::uint64_t>(file_size));
  return Ok{};
}

}  // namespace detail

namespace {

using detail::FileProgress;
using detail::RosTopics;

struct BagFiles {
  std::vector<std::string> files;
  bool compressed_messages = false;  // compression_mode MESSAGE
  bool compressed_files = false;     // compression_mode FILE: each file a zstd frame
  std::string format;
  std::vector<std::string> warnings;
};

// The number in a rosbag2 file's name ("bag_12.db3"), for their order when no
// metadata.yaml gives it.
long file_number(const fs::path& p) {
  const std::string stem = p.stem().string();
  const auto underscore = stem.rfind('_');
  if (underscore == std::string::npos) return -1;
  try {
    return std::stol(stem.substr(underscore + 1));
  } catch (const std::exception&) {
    return -1;
  }
}

Expected<BagFiles> bag_files(const std::string& path) {
  BagFiles bag;
  if (!fs::is_directory(path)) {
    bag.files.push_back(path);
    bag.format = "rosbag2 sqlite3 file";
    return bag;
  }
  const fs::path folder(path);
  const fs::path metadata = folder / "metadata.yaml";
  if (!fs::exists(metadata)) {
    std::vector<fs::path> found;
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string ext = entry.path().extension().string();
      if (ext == ".db3" || ext == ".mcap") found.push_back(entry.path());
    }
    if (found.empty()) return Error{fmt::format("{}: a folder with no metadata.yaml, .db3 or .mcap file", path)};
    std::sort(found.begin(), found.end(), [](const fs::path& a, const fs::path& b) {
      return std::pair(file_number(a), a.string()) < std::pair(file_number(b), b.string());
    });
    for (const auto& f : found) bag.files.push_back(f.string());
    bag.format = "rosbag2 folder without metadata.yaml";
    bag.warnings.push_back(fmt::format(
        "{}: no metadata.yaml (a recording that was not closed?): read its {} files in the order of their numbers",
        path, found.size()));
    return bag;
  }
  try {
    const YAML::Node root = YAML::LoadFile(metadata.string());
    const YAML::Node info = root["rosbag2_bagfile_information"];
    if (!info || !info.IsMap()) {
      return Error{fmt::format("{}: expected a rosbag2_bagfile_information map", metadata.string())};
    }
    const std::string storage = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "";
    const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
    const std::string compression = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!mode.empty() && mode != "NONE" && compression != "zstd") {
      return Error{fmt::format("{}: compression_format \"{}\", expected zstd (the one rosbag2 ships)",
                               metadata.string(), compression)};
    }
    bag.compressed_messages = mode == "MESSAGE";
    bag.compressed_files = mode == "FILE";
    if (!mode.empty() && mode != "NONE" && mode != "MESSAGE" && mode != "FILE") {
      return Error{fmt::format("{}: compression_mode \"{}\", expected MESSAGE, FILE or none", metadata.string(), mode)};
    }
    const YAML::Node paths = info["relative_file_paths"];
    if (!paths || !paths.IsSequence() || paths.size() == 0) {
      return Error{fmt::format("{}: expected relative_file_paths, a list of the bag's files", metadata.string())};
    }
    for (const auto& p : paths) bag.files.push_back((folder / p.as<std::string>()).string());
    bag.format = fmt::format("rosbag2 ({}, metadata version {})", storage.empty() ? "sqlite3" : storage,
                             info["version"] ? info["version"].as<std::string>() : "?");
  } catch (const YAML::Exception& e) {
    return Error{fmt::format("{}:{}:{}: {}", metadata.string(), e.mark.line + 1, e.mark.column + 1, e.msg)};
  }
  return bag;
}

// A file of compression_mode FILE, decompressed into a temporary file removed on
// destruction: sqlite reads files, not streams.
class Decompressed {
 public:
  ~Decompressed() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  const std::string& path() const { return path_; }

  Status open(const std::string& compressed) {
    // The name without ".zstd" keeps the extension that says what the file is.
    const std::string name = fs::path(compressed).stem().filename().string();
    std::string pattern = (fs::temp_directory_path() / ("triax-XXXXXX-" + name)).string();
    const int fd = mkstemps(pattern.data(), static_cast<int>(name.size() + 1));
    if (fd < 0) return Error{fmt::format("{}: cannot make a temporary file to decompress it into", compressed)};
    path_ = pattern;
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(fdopen(fd, "wb"), &std::fclose);
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(compressed.c_str(), "rb"), &std::fclose);
    if (!out || !in) return Error{fmt::format("{}: cannot open to decompress", compressed)};
    std::unique_ptr<ZSTD_DStream, std::size_t (*)(ZSTD_DStream*)> z(ZSTD_createDStream(), &ZSTD_freeDStream);
    std::vector<std::uint8_t> in_buf(ZSTD_DStreamInSize()), out_buf(ZSTD_DStreamOutSize());
    std::size_t hint = 1, got = 0;
    while ((got = std::fread(in_buf.data(), 1, in_buf.size(), in.get())) > 0) {
      ZSTD_inBuffer input{in_buf.data(), got, 0};
      while (input.pos < input.size) {
        ZSTD_outBuffer output{out_buf.data(), out_buf.size(), 0};
        hint = ZSTD_decompressStream(z.get(), &output, &input);
        if (ZSTD_isError(hint)) {
          return Error{fmt::format("{}: not zstd as its metadata.yaml says: {}", compressed, ZSTD_getErrorName(hint))};
        }
        if (std::fwrite(out_buf.data(), 1, output.pos, out.get()) != output.pos) {
          return Error{fmt::format("{}: cannot write its decompressed copy to {}", compressed, path_)};
        }
      }
    }
    if (hint != 0) return Error{fmt::format("{}: the zstd stream ends early (a file cut short)", compressed)};
    return Ok{};
  }

 private:
  std::string path_;
};

Status read_into(const std::string& path, const LogStream* wanted, const LogSink& sink, LogContents& contents,
                 const ProgressCallback& progress) {
  contents.path = path;
  auto bag = bag_files(path);
  if (!bag) return bag.error();
  contents.format = bag->format;
  contents.warnings = bag->warnings;
  RosTopics topics(wanted, sink);
  FileProgress file_progress{progress, 0, 0};
  std::vector<std::uint64_t> sizes;
  for (const auto& f : bag->files) {
    std::error_code ec;
    sizes.push_back(fs::file_size(f, ec));
    if (ec) return Error{fmt::format("{}: a file of the bag that cannot be read: {}", f, ec.message())};
    file_progress.total += sizes.back();
  }
  for (std::size_t k = 0; k < bag->files.size(); ++k) {
    const std::string& listed = bag->files[k];
    Decompressed copy;
    std::string file = listed;
    if (bag->compressed_files) {
      if (auto s = copy.open(listed); !s) return s;
      file = copy.path();
    }
    Status s = is_mcap(file)
                   ? detail::read_mcap_file(file, topics, contents.warnings, contents.description, file_progress)
                   : detail::read_db3_file(file, bag->compressed_messages, topics, contents.warnings, file_progress);
    if (!s) return s;
    file_progress.done_before += sizes[k];
  }
  topics.finish(contents);
  return Ok{};
}

}  // namespace

bool is_rosbag2(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      const std::string ext = entry.path().extension().string();
      if (entry.path().filename() == "metadata.yaml" || ext == ".db3" || ext == ".mcap") return true;
    }
    return false;
  }
  return detail::file_starts_with(path, detail::kSqliteMagic);
}

Expected<LogContents> inspect_rosbag2(const std::string& path, const ProgressCallback& progress) {
  LogContents contents;
  if (auto s = read_into(path, nullptr, {}, contents, progress); !s) return s.error();
  return contents;
}

Status read_rosbag2(const std::string& path, const LogStream& stream, const LogSink& sink,
                    const ProgressCallback& progress) {
  LogContents contents;
  return read_into(path, &stream, sink, contents, progress);
}

}  // namespace triax::io
