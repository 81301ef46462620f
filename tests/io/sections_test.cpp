#include "triax/io/sections.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"

namespace triax::io {
namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(Sections, ASectionListIsReadSortedAndItsMistakesNamed) {
  test::TempDir dir;
  const auto good = dir.file("s.json");
  write(good, R"({"x_rot": {"start": 50, "end": 90}, "x_p": {"start": 0, "end": 40}})");
  auto s = read_sections_json(good);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_EQ(s->size(), 2u);
  EXPECT_EQ((*s)[0].name, "x_p");
  EXPECT_EQ((*s)[1].begin, 50u);
  EXPECT_EQ((*s)[1].end, 90u);
  const std::pair<const char*, const char*> bad[] = {
      {R"({"x_p": {"start": 0})", "not JSON"},
      {R"([1, 2])", "expected an object of sections"},
      {R"({"x_p": {"start": -3, "end": 4}})", "with rows >= 0"},
      {R"({"x_p": {"start": 9, "end": 4}})", "ends (row 4) where or before it starts (row 9)"},
  };
  for (const auto& [text, says] : bad) {
    const auto path = dir.file("bad.json");
    write(path, text);
    auto r = read_sections_json(path);
    ASSERT_FALSE(r) << text;
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(path), std::string::npos) << r.error().message;
  }
  EXPECT_FALSE(read_sections_json(dir.file("missing.json")));
}

TEST(Sections, ALabelColumnGivesItsRunsInRowOrder) {
  test::TempDir dir;
  const auto csv = dir.file("a.csv");
  write(csv, "part,ax,ay\nx_p,1,2\nx_p,1,2\nx_rot,3,4\n\nx_p,5,6\n");
  auto s = sections_from_label_column(csv, "part", 4);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_EQ(s->size(), 3u);
  EXPECT_EQ((*s)[0].name, "x_p");
  EXPECT_EQ((*s)[0].end, 2u);
  EXPECT_EQ((*s)[1].name, "x_rot");
  EXPECT_EQ((*s)[2].begin, 3u);
  auto missing = sections_from_label_column(csv, "label", 4);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no column named \"label\" (the header has part, ax, ay)"), std::string::npos)
      << missing.error().message;
  auto count = sections_from_label_column(csv, "part", 5);
  ASSERT_FALSE(count);
  EXPECT_NE(count.error().message.find("labels 4 rows, the recording has 5"), std::string::npos)
      << count.error().message;
}

}  // namespace
}  // namespace triax::io
