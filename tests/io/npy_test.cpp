#include "triax/io/npy.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "test_helpers.hpp"

namespace triax::io {
namespace {

// A .npy file as numpy writes it: magic, version, header padded to 64 bytes, data.
template <class T>
std::string npy_bytes(const std::vector<T>& data, std::size_t rows, std::size_t cols, bool fortran) {
  const char* descr = sizeof(T) == 8 ? "<f8" : "<f4";
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': " + (fortran ? "True" : "False") +
                     ", 'shape': (" + std::to_string(rows) + ", " + std::to_string(cols) + "), }";
  while ((10 + dict.size() + 1) % 64 != 0) dict += ' ';
  dict += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xFF);
  out += static_cast<char>(dict.size() >> 8);
  out += dict;
  out.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(T));
  return out;
}

TEST(Npy, ReadsFloat32AndFloat64InBothOrders) {
  test::TempDir dir;
  const std::size_t rows = 70000, cols = 4;  // more than one block
  std::vector<double> c_order(rows * cols), f_order(rows * cols);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = static_cast<double>(r) + 0.25 * static_cast<double>(c);
      c_order[r * cols + c] = v;
      f_order[c * rows + r] = v;
    }
  }
  std::vector<float> c_order32(c_order.begin(), c_order.end());
  const auto a = dir.write("a.npy", npy_bytes(c_order, rows, cols, false));
  const auto b = dir.write("b.npy", npy_bytes(f_order, rows, cols, true));
  const auto c = dir.write("c.npy", npy_bytes(c_order32, rows, cols, false));
  for (const auto& path : {a, b, c}) {
    auto h = inspect_npy(path);
    ASSERT_TRUE(h) << h.error().message;
    EXPECT_EQ(h->rows, rows);
    EXPECT_EQ(h->cols, cols);
    std::vector<double> got;
    auto s = read_npy_columns(*h, {3, 1},
                              [&](const std::vector<std::vector<double>>& block, std::size_t n, std::size_t first) {
                                EXPECT_EQ(first, got.size() / 2);
                                for (std::size_t r = 0; r < n; ++r) {
                                  got.push_back(block[0][r]);
                                  got.push_back(block[1][r]);
                                }
                              });
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(got.size(), 2 * rows);
    EXPECT_EQ(got[2 * 65537], 65537.75);
    EXPECT_EQ(got[2 * 65537 + 1], 65537.25);
  }
}

TEST(Npy, ClearErrors) {
  test::TempDir dir;
  EXPECT_NE(inspect_npy(dir.write("x.npy", "hello")).error().message.find("not a .npy file"), std::string::npos);
  std::vector<double> d = {1, 2, 3};
  std::string bytes = npy_bytes(d, 3, 1, false);
  const auto truncated = dir.write("t.npy", bytes.substr(0, bytes.size() - 8));
  EXPECT_NE(inspect_npy(truncated).error().message.find("truncated"), std::string::npos);
  std::string ints = bytes;
  ints.replace(ints.find("<f8"), 3, "<i8");
  EXPECT_NE(inspect_npy(dir.write("i.npy", ints)).error().message.find("expected little-endian float32 or float64"),
            std::string::npos);
  std::vector<double> bad = {1, std::nan(""), 3};
  auto h = inspect_npy(dir.write("n.npy", npy_bytes(bad, 3, 1, false)));
  ASSERT_TRUE(h);
  auto s = read_npy_columns(*h, {0}, [](const std::vector<std::vector<double>>&, std::size_t, std::size_t) {});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("row 2 column 1: found nan, expected a finite number"), std::string::npos)
      << s.error().message;
}

}  // namespace
}  // namespace triax::io
