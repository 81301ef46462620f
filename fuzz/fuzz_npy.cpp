// The .npy reader: the header, then every column block by block.
#include <cmath>
#include <cstdlib>

#include "input_file.hpp"
#include "triax/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = triax::fuzz::write_input(data, size, ".npy");
  auto header = triax::io::inspect_npy(path);
  if (!header) return 0;
  std::vector<int> columns;
  for (std::size_t c = 0; c < header->cols && c < 16; ++c) columns.push_back(static_cast<int>(c));
  std::size_t rows = 0;
  (void)triax::io::read_npy_columns(*header, columns,
                                    [&](const std::vector<std::vector<double>>& block, std::size_t n, std::size_t) {
                                      for (const auto& column : block) {
                                        for (std::size_t i = 0; i < n; ++i) {
                                          if (!std::isfinite(column[i])) std::abort();
                                        }
                                      }
                                      rows += n;
                                    });
  if (rows > header->rows) std::abort();
  return 0;
}
