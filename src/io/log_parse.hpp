// The two things every log reader does with its Parser (constructed from the path and a
// ByteSource, with `contents`, `wanted`, `sink` and `run(progress)`): inspect the whole log,
// or read one stream of it. Internal header.
#pragma once

#include <string>

#include "byte_source.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io::detail {

template <class Parser>
Expected<LogContents> inspect_with(const std::string& path, const ProgressCallback& progress) {
  auto source = ByteSource::open(path);
  if (!source) return source.error();
  Parser parser(path, std::move(*source));
  if (auto s = parser.run(progress); !s) return s.error();
  return std::move(parser.contents);
}

template <class Parser>
Status read_with(const std::string& path, const LogStream& stream, const LogSink& sink,
                 const ProgressCallback& progress) {
  auto source = ByteSource::open(path);
  if (!source) return source.error();
  Parser parser(path, std::move(*source));
  parser.wanted = &stream;
  parser.sink = sink;
  return parser.run(progress);
}

}  // namespace triax::io::detail
