#include "triax/io/mcap.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string_view>

#include "byte_source.hpp"
#include "decompress.hpp"
#include "ros_files.hpp"

namespace triax::io {
namespace detail {
namespace {

constexpr std::array<std::uint8_t, 8> kMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};
constexpr std::uint64_t kFooterBody = 20;  // summary_start, summary_offset_start, summary_crc
constexpr std::uint64_t kLargestRecord = std::uint64_t{1} << 31;

using Bytes = std::span<const std::uint8_t>;

// A record's body, field by field (little-endian; strings and byte arrays behind a uint32
// length). Past its end every field reads as empty and ok() turns false.
class Body {
 public:
  explicit Body(Bytes b) : b_(b) {}
  bool ok() const { return ok_; }
  template <class T>
  T get() {
    if (!ok_ || sizeof(T) > b_.size() - pos_) {
      ok_ = false;
      return T{};
    }
    const T v = little<T>(b_.data() + pos_);
    pos_ += sizeof(T);
    return v;
  }
  Bytes bytes(std::uint64_t n) {
    if (!ok_ || n > b_.size() - pos_) {
      ok_ = false;
      return {};
    }
    const Bytes out = b_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return out;
  }
  std::string string() {
    const Bytes s = bytes(get<std::uint32_t>());
    return std::string(s.begin(), s.end());
  }
  Bytes rest() { return bytes(b_.size() - pos_); }

 private:
  Bytes b_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

struct Channel {
  int handle = -1;
  RosEncoding encoding = RosEncoding::cdr;
};

class Parser {
 public:
  Parser(const std::string& path, ByteSource& src, RosTopics& topics, std::vector<std::string>& warnings,
         std::vector<std::string>& description)
      : path_(path), src_(src), topics_(topics), warnings_(warnings), description_(description) {}

  void run(const FileProgress& progress);

 private:
  // One top-level record at the source's offset: false at the end, the data's end or damage.
  bool next(std::uint8_t* op, Bytes* body);
  // The records of a chunk or a summary: false where one runs past the end.
  bool records(Bytes bytes);
  void record(std::uint8_t op, Bytes body);
  void chunk(Bytes body, std::uint64_t at);
  // The schemas and channels of the summary, read first (as a ROS 1 bag's index), so that a
  // damaged chunk holding a channel's first record does not lose its messages.
  void summary();

  const std::string& path_;
  ByteSource& src_;
  RosTopics& topics_;
  std::vector<std::string>& warnings_;
  std::vector<std::string>& description_;
  std::map<std::uint16_t, std::string> schemas_;  // their names, the message types
  std::map<std::uint16_t, Channel> channels_;
  std::vector<std::uint8_t> chunk_;
};

void Parser::run(const FileProgress& progress) {
  summary();
  src_.seek(kMagic.size());
  std::uint64_t last_progress = 0;
  while (!src_.at_end()) {
    const std::uint64_t at = src_.offset();
    std::uint8_t op = 0;
    Bytes body;
    if (!next(&op, &body)) break;
    if (op == kFooter || op == kDataEnd) break;  // what follows is the summary, read first
    if (op == kChunk) {
      chunk(body, at);
    } else {
      record(op, body);
    }
    if (src_.offset() - last_progress > (std::uint64_t{1} << 22)) {
      last_progress = src_.offset();
      progress(src_.offset());
    }
  }
  progress(src_.size());
}

bool Parser::next(std::uint8_t* op, Bytes* body) {
  const std::uint64_t at = src_.offset();
  // The closing magic of a file without a footer.
  if (auto end = src_.peek(kMagic.size());
      end && src_.size() - at == kMagic.size() && std::equal(kMagic.begin(), kMagic.end(), end->begin())) {
    return false;
  }
  auto head = src_.take(9);
  if (!head) {
    warnings_.push_back(fmt::format("{}:{}: the file ends within a record: read up to there", path_, at));
    return false;
  }
  *op = (*head)[0];
  const auto length = little<std::uint64_t>(head->data() + 1);
  if (length > src_.size() - src_.offset() || length > kLargestRecord) {
    warnings_.push_back(fmt::format("{}:{}: a record (opcode 0x{:02x}) of {} bytes, but {} are left: read up to there",
                                    path_, at, *op, length, src_.size() - src_.offset()));
    return false;
  }
  auto bytes = src_.take(static_cast<std::size_t>(length));
  if (!bytes) return false;
  *body = *bytes;
  return true;
}

bool Parser::records(Bytes bytes) {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 9) return false;
    const std::uint8_t op = bytes[pos];
    const auto length = little<std::uint64_t>(bytes.data() + pos + 1);
    if (length > bytes.size() - pos - 9) return false;
    record(op, bytes.subspan(pos + 9, static_cast<std::size_t>(length)));
    pos += 9 + static_cast<std::size_t>(length);
  }
  return true;
}

void Parser::record(std::uint8_t op, Bytes bytes) {
  Body body(bytes);
  switch (op) {
    case kHeader: {
      const std::string profile = body.string(), library = body.string();
      if (body.ok() && description_.empty()) {
        description_.push_back(fmt::format("profile {}", profile.empty() ? "(none)" : profile));
        if (!library.empty()) description_.push_back(fmt::format("written by {}", library));
      }
      break;
    }
    case kSchema: {
      const auto id = body.get<std::uint16_t>();
      std::string name = body.string();
      if (body.ok() && id != 0) schemas_.emplace(id, std::move(name));
      break;
    }
    case kChannel: {
      const auto id = body.get<std::uint16_t>();
      const auto schema = body.get<std::uint16_t>();
      const std::string topic = body.string(), encoding = body.string();
      if (!body.ok() || channels_.count(id)) break;
      Channel c;
      auto type = schemas_.find(schema);
      if (type != schemas_.end() && (encoding == "cdr" || encoding == "ros1")) {
        c.handle = topics_.topic(topic, type->second);
        c.encoding = encoding == "cdr" ? RosEncoding::cdr : RosEncoding::ros1;
      }
      channels_.emplace(id, c);
      break;
    }
    case kMessage: {
      const auto channel = body.get<std::uint16_t>();
      body.get<std::uint32_t>();  // sequence
      const auto log_time = body.get<std::uint64_t>();
      body.get<std::uint64_t>();  // publish_time
      const Bytes data = body.rest();
      auto it = channels_.find(channel);
      if (!body.ok() || it == channels_.end() || !topics_.needed(it->second.handle)) break;
      topics_.message(it->second.handle, it->second.encoding, data, static_cast<std::int64_t>(log_time));
      break;
    }
    default:  // indexes, statistics, attachments, metadata: nothing a stream needs
      break;
  }
}

void Parser::chunk(Bytes bytes, std::uint64_t at) {
  Body body(bytes);
  body.get<std::uint64_t>();  // message_start_time
  body.get<std::uint64_t>();  // message_end_time
  const auto size = body.get<std::uint64_t>();
  const auto crc = body.get<std::uint32_t>();
  const std::string compression = body.string();
  const Bytes records_bytes = body.bytes(body.get<std::uint64_t>());
  if (!body.ok() || size > kLargestRecord) {
    warnings_.push_back(fmt::format("{}:{}: a chunk whose fields run past its record: skipped", path_, at));
    return;
  }
  Bytes inner = records_bytes;
  if (!compression.empty()) {
    const auto codec = compression == "zstd" || compression == "lz4" ? compression_named(compression) : std::nullopt;
    if (!codec) {
      warnings_.push_back(fmt::format("{}:{}: a chunk compressed with \"{}\", expected none, zstd or lz4: skipped",
                                      path_, at, compression));
      return;
    }
    if (!decompress(*codec, records_bytes, static_cast<std::size_t>(size), chunk_)) {
      warnings_.push_back(fmt::format("{}:{}: a {} chunk that does not decompress to its {} bytes: skipped", path_, at,
                                      compression, size));
      return;
    }
    inner = Bytes(chunk_.data(), static_cast<std::size_t>(size));
  } else if (inner.size() != size) {
    warnings_.push_back(
        fmt::format("{}:{}: a chunk of {} bytes that says it holds {}: skipped", path_, at, inner.size(), size));
    return;
  }
  // A CRC of zero means none was computed.
  if (crc != 0 && crc32(inner) != crc) {
    warnings_.push_back(fmt::format("{}:{}: a chunk whose CRC does not match its records: skipped", path_, at));
    return;
  }
  if (!records(inner)) {
    warnings_.push_back(fmt::format("{}:{}: a chunk whose records run past its end: read up to there", path_, at));
  }
}

void Parser::summary() {
  const std::uint64_t footer_size = 9 + kFooterBody + kMagic.size();
  if (src_.size() < kMagic.size() + footer_size) return;
  const std::uint64_t footer_at = src_.size() - footer_size;
  src_.seek(footer_at);
  auto footer = src_.take(static_cast<std::size_t>(footer_size));
  if (!footer || (*footer)[0] != kFooter || little<std::uint64_t>(footer->data() + 1) != kFooterBody ||
      !std::equal(kMagic.begin(), kMagic.end(), footer->end() - kMagic.size())) {
    return;  // a file not closed (the normal case after a crash): no summary
  }
  const auto summary_start = little<std::uint64_t>(footer->data() + 9);
  if (summary_start < kMagic.size() || summary_start >= footer_at) return;
  src_.seek(summary_start);
  auto bytes = src_.take(static_cast<std::size_t>(footer_at - summary_start));
  if (bytes) records(*bytes);
}

}  // namespace

Status read_mcap_file(const std::string& path, RosTopics& topics, std::vector<std::string>& warnings,
                      std::vector<std::string>& description, const FileProgress& progress) {
  auto source = ByteSource::open(path);
  if (!source) return source.error();
  auto magic = source->take(kMagic.size());
  if (!magic || !std::equal(kMagic.begin(), kMagic.end(), magic->begin())) {
    return Error{fmt::format("{}: not an MCAP file (expected its magic, 0x89 \"MCAP0\\r\\n\", first)", path)};
  }
  Parser parser(path, *source, topics, warnings, description);
  parser.run(progress);
  return Ok{};
}

}  // namespace detail

bool is_mcap(const std::string& path) { return detail::file_starts_with(path, detail::kMagic); }

namespace {

Status read_into(const std::string& path, const LogStream* wanted, const LogSink& sink, LogContents& contents,
                 const ProgressCallback& progress) {
  contents.path = path;
  contents.format = "MCAP";
  detail::RosTopics topics(wanted, sink);
  detail::FileProgress file_progress{progress, 0, 0};
  // A file that cannot be opened is read_mcap_file's error to give.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  file_progress.total = ec ? 0 : size;
  if (auto s = detail::read_mcap_file(path, topics, contents.warnings, contents.description, file_progress); !s) {
    return s;
  }
  topics.finish(contents);
  return Ok{};
}

}  // namespace

Expected<LogContents> inspect_mcap(const std::string& path, const ProgressCallback& progress) {
  LogContents contents;
  if (auto s = read_into(path, nullptr, {}, contents, progress); !s) return s.error();
  return contents;
}

Status read_mcap(const std::string& path, const LogStream& stream, const LogSink& sink,
                 const ProgressCallback& progress) {
  LogContents contents;
  return read_into(path, &stream, sink, contents, progress);
}

}  // namespace triax::io
