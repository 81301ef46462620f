// A line of plain decimals read four fields at a time, in 512-bit registers, where the
// processor has AVX-512 (F, BW, DQ, VBMI, VBMI2). The one-field-at-a-time path
// (parse_decimal_field, sixteen-byte vectors) costs about a hundred instructions a field; here
// the separators' places come from one compress of the line's 128 bytes, each wanted field is
// gathered right-aligned into a 16-byte lane of its own, and the checks, the dot's removal,
// the joining of the digits, the conversion and the division are done for four fields at
// once. The doubles are parse_decimal_field's: a mantissa below 10^15 over an exact power of
// ten, rounded once (IEEE division): Clinger's exact path, so fast_float's answer bit for bit.
// Internal header.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace triax::io::detail {

// Whether this processor (and the environment: TRIAX_NO_AVX512 set to anything turns it off,
// for tests and comparisons) runs WideLineParser.
bool wide_lines_available();

class WideLineParser {
 public:
  // `fields`: the line's field count; `separator`: the byte between two fields; `wanted`: the
  // (column, slot) pairs to store, columns increasing.
  WideLineParser(std::size_t fields, char separator, const std::vector<std::pair<std::size_t, int>>& wanted);

  // Whether parse may be called: the processor has it, and the layout suits (2 to 63 fields,
  // at least one wanted).
  bool usable() const { return usable_; }

  // The line starting at p (128 bytes readable from p) when it is `fields` plain decimals
  // ("-12.345", "7", ".5": at most 15 digits and a dot after an optional '-') between single
  // separators, its '\n' (or "\r\n") within 128 bytes and before `end`: its wanted fields into
  // column[slot][at] and the line's length without the '\n'. -1 for anything else, with
  // nothing promised about column[.][at]: the careful path then reads the line.
  std::ptrdiff_t parse(const char* p, const char* end, double* const* column, std::size_t at) const;

 private:
  // Four wanted fields, one to a 16-byte lane: the bytes that pick each lane's field's end
  // and begin out of the separators' places (every byte of a lane the same), the lanes whose
  // field is the first (begins at 0) or the last (ends at the line's end), and where each goes.
  struct Group {
    alignas(64) std::array<std::uint8_t, 64> end_index{};
    alignas(64) std::array<std::uint8_t, 64> begin_index{};
    std::uint64_t first_lanes = 0;
    std::uint64_t last_lanes = 0;
    std::array<int, 4> slots{};
    int count = 0;  // lanes in use; the rest repeat lane 0
  };

  std::size_t fields_;
  char separator_;
  std::vector<Group> groups_;
  bool usable_ = false;
};

}  // namespace triax::io::detail
