#include "triax/io/rosbag.hpp"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string_view>

#include "byte_source.hpp"
#include "log_parse.hpp"
#include "stream_collector.hpp"

namespace triax::io {
namespace {

using detail::ByteSource;
using detail::little;
using detail::StreamCollector;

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

// ROS 1 serialization: little-endian, no padding; a string is a uint32 length and its bytes.
class Reader {
 public:
  explicit Reader(Bytes b) : b_(b) {}
  template <class T>
  std::optional<T> get() {
    if (sizeof(T) > b_.size() - pos_) return std::nullopt;
    const T v = little<T>(b_.data() + pos_);
    pos_ += sizeof(T);
    return v;
  }
  bool skip(std::size_t n) {
    if (n > b_.size() - pos_) return false;
    pos_ += n;
    return true;
  }
  bool skip_string() {
    const auto n = get<std::uint32_t>();
    return n && skip(*n);
  }
  std::optional<Eigen::Vector3d> vector3() {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) {
      const auto x = get<double>();
      if (!x) return std::nullopt;
      v[k] = *x;
    }
    return v;
  }

 private:
  Bytes b_;
  std::size_t pos_ = 0;
};

enum class MessageType { imu, magnetic_field };

struct Connection {
  std::string topic;
  std::optional<MessageType> type;
  StreamCollector* collector = nullptr;
};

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
  // `data` into chunk_, exactly `size` bytes of it (false otherwise).
  bool decompress(const std::string& compression, Bytes data, std::size_t size);
  // The connections written again after the chunks (where index_pos points), read first, so
  // that a damaged chunk holding a connection's first record does not lose its messages.
  void connections_at(std::uint64_t index_pos);
  // One top-level record at the source's offset: false at the end or at damage (`warning` set).
  bool next(Fields* header, Bytes* data, std::string* warning);

  std::string path_;
  ByteSource src_;
  std::map<std::uint32_t, Connection> connections_;
  std::map<std::string, StreamCollector> streams_;  // by topic
  std::vector<std::uint8_t> chunk_;
};

Status Parser::run(const ProgressCallback& progress) {
  contents.path = path_;
  contents.format = "ROS 1 bag 2.0";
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
  for (auto& [topic, c] : streams_) {
    c.finish(sink);
    contents.streams.push_back(c.stream());
  }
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
    // The buffer grows with what decompresses, never to a size the header only claims.
    if (!decompress(compression, data, *size)) {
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

bool Parser::decompress(const std::string& compression, Bytes data, std::size_t size) {
  chunk_.clear();
  std::size_t done = 0;
  const auto grow = [&] {
    chunk_.resize(std::min(size, std::max<std::size_t>(2 * chunk_.size(), 1u << 16)));
    return chunk_.size() > done;
  };
  if (compression == "bz2") {
    bz_stream z{};
    if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK) return false;
    z.next_in = const_cast<char*>(reinterpret_cast<const char*>(data.data()));
    z.avail_in = static_cast<unsigned int>(data.size());
    int rc = BZ_OK;
    while (rc == BZ_OK && grow()) {
      z.next_out = reinterpret_cast<char*>(chunk_.data() + done);
      z.avail_out = static_cast<unsigned int>(chunk_.size() - done);
      rc = BZ2_bzDecompress(&z);
      const std::size_t before = done;
      done = chunk_.size() - z.avail_out;
      if (rc == BZ_OK && done == before && z.avail_in == 0) break;  // the input ran out first
    }
    BZ2_bzDecompressEnd(&z);
    return rc == BZ_STREAM_END && done == size;
  }
  // roslz4 writes the LZ4 frame format.
  LZ4F_dctx* context = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) return false;
  std::size_t read = 0, hint = 1;
  while (hint != 0 && read < data.size() && grow()) {
    std::size_t out = chunk_.size() - done, in = data.size() - read;
    hint = LZ4F_decompress(context, chunk_.data() + done, &out, data.data() + read, &in, nullptr);
    if (LZ4F_isError(hint)) break;
    done += out;
    read += in;
  }
  LZ4F_freeDecompressionContext(context);
  return !LZ4F_isError(hint) && hint == 0 && done == size;
}

void Parser::connection(const Fields& header, Bytes data) {
  const auto id = u32_field(header, "conn");
  if (!id || connections_.count(*id)) return;  // connections are written again after the chunks
  const auto fields = fields_of(data);
  Connection c;
  c.topic = text_field(header, "topic");
  if (c.topic.empty()) c.topic = text_field(fields, "topic");
  const std::string type = text_field(fields, "type");
  if (type == "sensor_msgs/Imu") c.type = MessageType::imu;
  if (type == "sensor_msgs/MagneticField") c.type = MessageType::magnetic_field;
  if (c.type && !c.topic.empty()) {
    auto it = streams_.find(c.topic);
    if (it == streams_.end()) {
      LogStream s;
      s.name = s.topic = c.topic;
      s.instance = 0;
      if (*c.type == MessageType::imu) {
        s.sensors = {Sensor::accelerometer, Sensor::gyroscope};
      } else {
        s.sensors = {Sensor::magnetometer};
      }
      s.units = {"m/s^2", "rad/s", "T"};
      s.note = "sensor_msgs/" + std::string(*c.type == MessageType::imu ? "Imu" : "MagneticField") +
               " at its header stamps (REP 103 units)";
      const bool chosen = wanted && wanted->topic == s.topic;
      it = streams_.emplace(c.topic, StreamCollector(std::move(s), chosen)).first;
    }
    c.collector = &it->second;
  }
  connections_.emplace(*id, std::move(c));
}

void Parser::message(const Fields& header, Bytes data) {
  const auto id = u32_field(header, "conn");
  if (!id) return;
  auto it = connections_.find(*id);
  if (it == connections_.end() || !it->second.collector) return;
  StreamCollector& c = *it->second.collector;
  if (wanted && !c.wanted()) return;
  Reader r(data);
  // std_msgs/Header: seq, stamp (sec, nsec), frame_id.
  const auto seq = r.get<std::uint32_t>();
  const auto sec = r.get<std::uint32_t>();
  const auto nsec = r.get<std::uint32_t>();
  if (!seq || !sec || !nsec || !r.skip_string()) {
    c.skip();
    return;
  }
  std::int64_t t_ns = static_cast<std::int64_t>(*sec) * 1'000'000'000 + *nsec;
  if (t_ns == 0) {
    // No stamp: the time the bag recorded the message.
    auto time = header.find("time");
    if (time == header.end() || time->second.size() < 8) {
      c.skip();
      return;
    }
    t_ns = static_cast<std::int64_t>(little<std::uint32_t>(bytes_of(time->second))) * 1'000'000'000 +
           little<std::uint32_t>(bytes_of(time->second) + 4);
  }
  std::array<Eigen::Vector3d, 3> v;
  if (it->second.type == MessageType::imu) {
    // orientation (4), its covariance (9), angular_velocity, its covariance, linear_acceleration.
    if (!r.skip(13 * 8)) {
      c.skip();
      return;
    }
    const auto gyro = r.vector3();
    const bool gyro_cov = r.skip(9 * 8);
    const auto acc = r.vector3();
    if (!gyro || !gyro_cov || !acc) {
      c.skip();
      return;
    }
    v[static_cast<int>(Sensor::gyroscope)] = *gyro;
    v[static_cast<int>(Sensor::accelerometer)] = *acc;
  } else {
    const auto field = r.vector3();
    if (!field) {
      c.skip();
      return;
    }
    v[static_cast<int>(Sensor::magnetometer)] = *field;
  }
  c.add(t_ns, v, std::nullopt, sink);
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
