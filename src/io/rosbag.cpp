#include "triax/io/rosbag.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string_view>

#include "byte_source.hpp"
#include "decompress.hpp"
#include "log_parse.hpp"
#include "ros_message.hpp"

namespace triax::io {
namespace {

using detail::ByteSource;
using detail::little;
using detail::RosTopics;

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::uint8_t kMessage = 0x02, kBagHeader = 0x03, kChunk = 0x05, kConnection = 0x07;
// No header is this long; a length beyond it is damage, not a record.
constexpr std::uint32_t kLongestHeader = 1u << 20;
constexpr std::uint64_t kLargestChunk = std::uint64_t{1} << 31;

using Bytes = std::span<const std::uint8_t>;

// A record's header: "name=value" fields, each behind its uint32 length. Copied: the bytes
// they came from move as the source reads on.
using Fields = std::map<std::string, std::string>;
Fields fields_of(Bytes header) {
  Fields out;
  std::size_t pos = 0;
  while (pos + 4 <= header.size()) {
    const auto length = little<std::uint32_t>(header.data() + pos);
    pos += 4;
    if (length > header.size() - pos) break;
    const Bytes field = header.subspan(pos, length);
    pos += length;
    const auto eq = std::find(field.begin(), field.end(), '=');
    if (eq == field.end()) continue;
    out.emplace(std::string(field.begin(), eq), std::string(eq + 1, field.end()));
  }
  return out;
}

const std::uint8_t* bytes_of(const std::string& s) { return reinterpret_cast<const std::uint8_t*>(s.data()); }

std::optional<std::uint32_t> u32_field(const Fields& f, const std::string& name) {
  auto it = f.find(name);
  if (it == f.end() || it->second.size() < 4) return std::nullopt;
  return little<std::uint32_t>(bytes_of(it->second));
}

std::string text_field(const Fields& f, const std::string& name) {
  auto it = f.find(name);
  return it == f.end() ? std::string() : it->second;
}

class Parser {
 public:
  Parser(std::string path, ByteSource source) : path_(std::move(path)), src_(std::move(source)) {}
  Status run(const ProgressCallback& progress);

  LogContents contents;
  const LogStream* wanted = nullptr;
  LogSink sink;

 private:
  // The records of a chunk: false where one does not fit (the rest is damage).
  bool records(Bytes bytes, std::uint64_t base);
  void record(const Fields& header, Bytes data, std::uint64_t at);
  void connection(const Fields& header, Bytes data);
  void message(const Fields& header, Bytes data);
  void chunk(const Fields& header, Bytes data, std::uint64_t at);
  // The connections written again after the chunks (where index_pos points), read first, so
  // that a damaged chunk holding a connection's first record does not lose its messages.
  void connections_at(std::uint64_t index_pos);
  // One top-level record at the source's offset: false at the end or at damage (`warning` set).
  bool next(Fields* header, Bytes* data, std::string* warning);

  std::string path_;
  ByteSource src_;
  std::map<std::uint32_t, int> connections_;  // their RosTopics handles
  std::optional<RosTopics> topics_;
  std::vector<std::uint8_t> chunk_;
};

Status Parser::run(const ProgressCallback& progress) {
  contents.path = path_;
  contents.format = "ROS 1 bag 2.0";
  topics_.emplace(wanted, sink);
  auto magic = src_.take(kMagic.size());
  if (!magic || !std::equal(kMagic.begin(), kMagic.end(), magic->begin())) {
    return Error{fmt::format("{}: not a ROS 1 bag (expected \"#ROSBAG V2.0\" on its first line)", path_)};
  }
  std::uint64_t last_progress = 0;
  while (!src_.at_end()) {
    const std::uint64_t at = src_.offset();
    Fields header;
    Bytes data;
    std::string warning;
    if (!next(&header, &data, &warning)) {
      if (!warning.empty()) contents.warnings.push_back(warning);
      break;
    }
    auto op = header.find("op");
    if (op != header.end() && op->second.size() == 1 && static_cast<std::uint8_t>(op->second[0]) == kBagHeader) {
      auto index = header.find("index_pos");
      if (index != header.end() && index->second.size() == 8) {
        const std::uint64_t resume = src_.offset();
        connections_at(little<std::uint64_t>(bytes_of(index->second)));
        src_.seek(resume);
      }
      continue;
    }
    record(header, data, at);
    if (progress && src_.offset() - last_progress > (std::uint64_t{1} << 22)) {
      last_progress = src_.offset();
      progress(src_.offset(), src_.size());
    }
  }
  topics_->finish(contents);
  if (progress) progress(src_.size(), src_.size());
  return Ok{};
}

bool Parser::next(Fields* header, Bytes* data, std::string* warning) {
  const std::uint64_t at = src_.offset();
  auto head_length = src_.take(4);
  if (!head_length) {
    *warning = fmt::format("{}:{}: the bag ends within a record: read up to there", path_, at);
    return false;
  }
  const std::uint32_t header_length = little<std::uint32_t>(head_length->data());
  if (header_length > kLongestHeader) {
    *warning = fmt::format("{}:{}: found a record header of {} bytes, expected at most {}: read up to there", path_, at,
                           header_length, kLongestHeader);
    return false;
  }
  auto header_bytes = src_.take(header_length);
  if (!header_bytes) {
    *warning = fmt::format("{}:{}: the bag ends within a record header: read up to there", path_, at);
    return false;
  }
  *header = fields_of(*header_bytes);
  auto data_length_bytes = src_.take(4);
  const std::uint64_t data_length = data_length_bytes ? little<std::uint32_t>(data_length_bytes->data()) : 0;
  if (!data_length_bytes || data_length > src_.size() - src_.offset()) {
    *warning = fmt::format("{}:{}: the bag ends within a record of {} bytes: read up to there", path_, at, data_length);
    return false;
  }
  auto bytes = src_.take(static_cast<std::size_t>(data_length));
  if (!bytes) return false;
  *data = *bytes;
  return true;
}

void Parser::connections_at(std::uint64_t index_pos) {
  if (index_pos < kMagic.size() || index_pos >= src_.size()) return;  // a bag not closed: no index
  src_.seek(index_pos);
  Fields header;
  Bytes data;
  std::string warning;
  while (!src_.at_end() && next(&header, &data, &warning)) {
    auto op = header.find("op");
    if (op != header.end() && op->second.size() == 1 && static_cast<std::uint8_t>(op->second[0]) == kConnection)
      connection(header, data);
  }
}

void Parser::record(const Fields& header, Bytes data, std::uint64_t at) {
  auto op = header.find("op");
  if (op == header.end() || op->second.size() != 1) return;
  switch (static_cast<std::uint8_t>(op->second[0])) {
    case kChunk:
      chunk(header, data, at);
      break;
    case kConnection:
      connection(header, data);
      break;
    case kMessage:
      message(header, data);
      break;
    default:  // bag header, index data, chunk info: nothing a stream needs
      break;
  }
}

// The records inside a chunk, which has no damage to read past: at the first record that does
// not fit, the rest of the chunk is left.
bool Parser::records(Bytes bytes, std::uint64_t base) {
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 4) return false;
    const auto header_length = little<std::uint32_t>(bytes.data() + pos);
    if (header_length > bytes.size() - pos - 4) return false;
    const Bytes header = bytes.subspan(pos + 4, header_length);
    pos += 4 + header_length;
    if (bytes.size() - pos < 4) return false;
    const auto data_length = little<std::uint32_t>(bytes.data() + pos);
    if (data_length > bytes.size() - pos - 4) return false;
    const Bytes data = bytes.subspan(pos + 4, data_length);
    pos += 4 + data_length;
    record(fields_of(header), data, base);
  }
  return true;
}

void Parser::chunk(const Fields& header, Bytes data, std::uint64_t at) {
  const std::string compression = text_field(header, "compression");
  const auto size = u32_field(header, "size");
  if (!size || *size > kLargestChunk) {
    contents.warnings.push_back(fmt::format("{}:{}: a chunk without its size: skipped", path_, at));
    return;
  }
  Bytes inner;
  if (compression == "none") {
    inner = data;
  } else if (compression == "bz2" || compression == "lz4") {
    if (!detail::decompress(*detail::compression_named(compression), data, *size, chunk_)) {
      contents.warnings.push_back(fmt::format("{}:{}: a {} chunk that does not decompress to its {} bytes: skipped",
                                              path_, at, compression, *size));
      return;
    }
    inner = Bytes(chunk_.data(), *size);
  } else {
    contents.warnings.push_back(fmt::format("{}:{}: a chunk compressed with \"{}\", expected none, bz2 or lz4: skipped",
                                            path_, at, compression));
    return;
  }
  if (!records(inner, at)) {
    contents.warnings.push_back(
        fmt::format("{}:{}: a chunk whose records run past its end: read up to there", path_, at));
  }
}

void Parser::connection(const Fields& header, Bytes data) {
  const auto id = u32_field(header, "conn");
  if (!id || connections_.count(*id)) return;  // connections are written again after the chunks
  const auto fields = fields_of(data);
  std::string topic = text_field(header, "topic");
  if (topic.empty()) topic = text_field(fields, "topic");
  connections_.emplace(*id, topics_->topic(topic, text_field(fields, "type")));
}

void Parser::message(const Fields& header, Bytes data) {
  const auto id = u32_field(header, "conn");
  if (!id) return;
  auto it = connections_.find(*id);
  if (it == connections_.end() || !topics_->needed(it->second)) return;
  // The time the bag recorded the message, for messages without a stamp.
  std::int64_t receive_ns = 0;
  if (auto time = header.find("time"); time != header.end() && time->second.size() >= 8) {
    receive_ns = static_cast<std::int64_t>(little<std::uint32_t>(bytes_of(time->second))) * 1'000'000'000 +
                 little<std::uint32_t>(bytes_of(time->second) + 4);
  }
  topics_->message(it->second, detail::RosEncoding::ros1, data, receive_ns);
}

}  // namespace
bool is_rosbag(const std::string& path) {
  std::array<std::uint8_t, 13> magic{};
  std::copy(kMagic.begin(), kMagic.end(), magic.begin());
  return detail::file_starts_with(path, magic);
}

Expected<LogContents> inspect_rosbag(const std::string& path, const ProgressCallback& progress) {
  return detail::inspect_with<Parser>(path, progress);
}

Status read_rosbag(const std::string& path, const LogStream& stream, const LogSink& sink,
                   const ProgressCallback& progress) {
  return detail::read_with<Parser>(path, stream, sink, progress);
}

}  // namespace triax::io
