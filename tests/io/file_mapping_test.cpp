#include "triax/io/file_mapping.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_helpers.hpp"
#include "triax/io/text_table.hpp"
#include "triax/sim/random.hpp"

namespace triax::io {
namespace {

using test::TempDir;

// Reading with mapping allowed, then without: the same table, or the same error.
struct Read {
  std::vector<std::vector<double>> values;
  std::size_t rows = 0;
  std::string error;
};
Read read(const std::string& path, int threads, bool mapped) {
  allow_file_mapping(mapped);
  Read out;
  auto format = inspect_text(path);
  if (!format) {
    out.error = format.error().message;
  } else {
    ReadOptions options;
    for (std::size_t c = 0; c < format->names.size(); ++c) options.columns.push_back(static_cast<int>(c));
    options.threads = threads;
    auto table = read_text_table(*format, options);
    if (table) {
      out.values = std::move(table->values), out.rows = table->rows;
    } else {
      out.error = table.error().message;
    }
  }
  allow_file_mapping(false);
  EXPECT_EQ(file_being_mapped(), nullptr);  // unmapped when the reading ends
  return out;
}

void expect_mapped_as_copied(const std::string& path) {
  for (const int threads : {1, 2}) {
    const Read copied = read(path, threads, false), mapped = read(path, threads, true);
    EXPECT_EQ(mapped.error, copied.error) << path << ", " << threads << " threads";
    EXPECT_EQ(mapped.rows, copied.rows) << path;
    EXPECT_EQ(mapped.values, copied.values) << path;
  }
}

// Blocks of a few MB whose lines cross their edges, comment lines longer than a block, and
// files whose last line has no end: where it falls inside the file's last page, and where
// the file ends exactly on a page (what follows is then the zero pages after the mapping).
TEST(FileMapping, MappedFilesReadAsCopiedOnes) {
  TempDir dir;
  sim::Random rng(8);
  std::string text = "t,x,y\n";
  for (int i = 0; i < 150000; ++i) {
    if (i % 40000 == 20000) {
      text.push_back('#');
      text.append(static_cast<std::size_t>(300000 + i), 'c');
      text.push_back('\n');
    }
    const int pad = static_cast<int>(rng.uniform() * 30);
    text += fmt::format("{},{:.{}f},{}\n", i, rng.uniform(), pad, i % 7);
  }
  text.pop_back();
  ASSERT_GT(text.size(), 4u << 20);
  expect_mapped_as_copied(dir.write("long.csv", text));
  std::string paged = text.substr(0, 2u << 20);
  paged.resize(paged.rfind('\n') + 1);
  // The last row's last value longer, to a page's end, and no line end after it.
  paged.pop_back();
  paged.append((4096 - paged.size() % 4096) % 4096, '9');
  ASSERT_EQ(paged.size() % 4096, 0u);
  expect_mapped_as_copied(dir.write("paged.csv", paged));
  expect_mapped_as_copied(dir.write("small.csv", "x,y\n1,2\n3,4"));
}

TEST(FileMapping, ErrorsAreFoundAtTheSameLineAndColumn) {
  TempDir dir;
  std::string text = "a,b\n";
  for (int i = 0; i < 400000; ++i) text += fmt::format("{},{}\n", i, i % 13);
  text.replace(text.size() - 40, 1, "x");  // a letter in the file's last block
  const Read copied = read(dir.write("bad.csv", text), 2, false);
  EXPECT_NE(copied.error, "");
  expect_mapped_as_copied(dir.file("bad.csv"));
}

}  // namespace
}  // namespace triax::io
