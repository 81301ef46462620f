#include "wide_line_parser.hpp"

#include <bit>
#include <cstdlib>

#include "line_fields.hpp"

#if defined(__x86_64__)
// GCC 12's AVX-512 headers leave the "undefined" vector of a masked intrinsic uninitialized
// on purpose, and then warn of it where one is inlined (GCC bug 105593).
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>
#define TRIAX_WIDE_LINES 1
#define TRIAX_AVX512 __attribute__((target("avx512f,avx512bw,avx512dq,avx512vbmi,avx512vbmi2")))
#endif

namespace triax::io::detail {

bool wide_lines_available() {
#if defined(TRIAX_WIDE_LINES)
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vbmi") &&
                          __builtin_cpu_supports("avx512vbmi2") && std::getenv("TRIAX_NO_AVX512") == nullptr;
  return yes;
#else
  return false;
#endif
}

WideLineParser::WideLineParser(std::size_t fields, char separator,
                               const std::vector<std::pair<std::size_t, int>>& wanted)
    : fields_(fields), separator_(separator) {
  if (fields < 2 || fields > 63 || wanted.empty() || !wide_lines_available()) return;
  for (std::size_t k = 0; k < wanted.size(); k += 4) {
    Group g;
    g.count = static_cast<int>(std::min<std::size_t>(4, wanted.size() - k));
    for (int lane = 0; lane < 4; ++lane) {
      // Lanes past the last field repeat the group's first: checked alike, never stored.
      const auto& [column, slot] = wanted[k + static_cast<std::size_t>(lane < g.count ? lane : 0)];
      g.slots[static_cast<std::size_t>(lane)] = slot;
      const std::uint64_t lane_bits = std::uint64_t{0xFFFF} << (16 * lane);
      // Field c ends at separator c (the line's end for the last) and begins past separator c - 1.
      for (int j = 0; j < 16; ++j) {
        g.end_index[static_cast<std::size_t>(16 * lane + j)] =
            static_cast<std::uint8_t>(column + 1 < fields ? column : 0);
        g.begin_index[static_cast<std::size_t>(16 * lane + j)] = static_cast<std::uint8_t>(column > 0 ? column - 1 : 0);
      }
      if (column == 0) g.first_lanes |= lane_bits;
      if (column + 1 == fields) g.last_lanes |= lane_bits;
    }
    groups_.push_back(g);
  }
  usable_ = true;
}

#if defined(TRIAX_WIDE_LINES)
namespace {

alignas(64) constexpr std::uint8_t kIota[64] = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15,
                                                16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31,
                                                32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47,
                                                48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63};
alignas(64) constexpr double kPowersOfTen[16] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                                 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};

TRIAX_AVX512 inline __m512i load(const void* p) { return _mm512_loadu_si512(p); }

// Bytes 0x00-0x1F and 0x7F, but the separator (a tab).
TRIAX_AVX512 inline std::uint64_t control_bytes(__m512i b, std::uint64_t separators) {
  return (_mm512_cmple_epu8_mask(b, _mm512_set1_epi8(0x1F)) | _mm512_cmpeq_epi8_mask(b, _mm512_set1_epi8(0x7F))) &
         ~separators;
}

// Each 16-byte lane's sum of its bytes, in both 64-bit halves of the lane.
TRIAX_AVX512 inline __m512i lane_sums(__m512i bytes) {
  const __m512i halves = _mm512_sad_epu8(bytes, _mm512_setzero_si512());
  return _mm512_add_epi64(halves, _mm512_shuffle_epi32(halves, _MM_PERM_BADC));
}

}  // namespace

TRIAX_AVX512 std::ptrdiff_t WideLineParser::parse(const char* p, const char* end, double* const* column,
                                                  std::size_t at) const {
  const __m512i lo = load(p), hi = load(p + 64);
  const __m512i separator = _mm512_set1_epi8(separator_);
  const std::uint64_t sep_lo = _mm512_cmpeq_epi8_mask(lo, separator), sep_hi = _mm512_cmpeq_epi8_mask(hi, separator);
  const std::uint64_t control_lo = control_bytes(lo, sep_lo), control_hi = control_bytes(hi, sep_hi);
  if ((control_lo | control_hi) == 0) return -1;  // a longer line
  // The fields end at the first control byte: the line's '\n', or the '\r' before it.
  const auto e =
      static_cast<unsigned>(control_lo != 0 ? std::countr_zero(control_lo) : 64 + std::countr_zero(control_hi));
  const std::size_t n = indexed_line_end(p, end, e);
  if (n == 0) return -1;
  const std::uint64_t in_lo = e >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << e) - 1;
  const std::uint64_t in_hi = e <= 64 ? 0 : (std::uint64_t{1} << (e - 64)) - 1;
  const std::uint64_t s_lo = sep_lo & in_lo, s_hi = sep_hi & in_hi;
  const auto count_lo = static_cast<unsigned>(std::popcount(s_lo));
  if (count_lo + static_cast<unsigned>(std::popcount(s_hi)) + 1 != fields_) return -1;  // the careful path says so

  // The separators' places in order: the first 64 bytes' compressed, then the rest's moved
  // up past them (fewer than 63 of them in all).
  const __m512i iota = load(kIota);
  const __m512i places_lo = _mm512_maskz_compress_epi8(s_lo, iota);
  const __m512i places_hi = _mm512_maskz_compress_epi8(s_hi, _mm512_add_epi8(iota, _mm512_set1_epi8(64)));
  const __m512i places =
      _mm512_mask_permutexvar_epi8(places_lo, ~((std::uint64_t{1} << count_lo) - 1),
                                   _mm512_sub_epi8(iota, _mm512_set1_epi8(static_cast<char>(count_lo))), places_hi);

  const __m512i lane_iota = _mm512_and_si512(iota, _mm512_set1_epi8(15));
  const __m512i zero = _mm512_setzero_si512();
  const __m512i one = _mm512_set1_epi8(1);
  const __m512d powers_lo = _mm512_load_pd(kPowersOfTen), powers_hi = _mm512_load_pd(kPowersOfTen + 8);
  // Lanes' bytes 0 (a field of 16 bytes after its sign, or longer, reaches them).
  constexpr std::uint64_t kLaneStarts = 0x0001000100010001u;
  std::uint64_t bad = 0;
  for (const Group& g : groups_) {
    const __m512i ends = _mm512_mask_mov_epi8(_mm512_permutexvar_epi8(load(g.end_index.data()), places), g.last_lanes,
                                              _mm512_set1_epi8(static_cast<char>(e)));
    const __m512i begins =
        _mm512_maskz_add_epi8(~g.first_lanes, _mm512_permutexvar_epi8(load(g.begin_index.data()), places), one);
    // Each lane: the 16 bytes ending at its field's end, at signed places -16..126 (those
    // before the line are outside every field, whatever the gather gives for them).
    const __m512i place = _mm512_add_epi8(ends, _mm512_sub_epi8(lane_iota, _mm512_set1_epi8(16)));
    const __m512i bytes = _mm512_permutex2var_epi8(lo, place, hi);
    const std::uint64_t in_field = _mm512_cmpge_epi8_mask(place, begins);
    const std::uint64_t minus =
        _mm512_cmpeq_epi8_mask(bytes, _mm512_set1_epi8('-')) & _mm512_cmpeq_epi8_mask(place, begins);
    const std::uint64_t body = in_field & ~minus;
    const __m512i values = _mm512_sub_epi8(bytes, _mm512_set1_epi8('0'));
    const std::uint64_t digits = _mm512_cmple_epu8_mask(values, _mm512_set1_epi8(9)) & body;
    const std::uint64_t dots = _mm512_cmpeq_epi8_mask(bytes, _mm512_set1_epi8('.')) & body;
    // Only digits and dots after the sign, at most 15 of them.
    bad |= (body & ~(digits | dots)) | (body & kLaneStarts);
    // Per lane: how many dots (at most one) and signs (in the 16s), where the dot is, a digit.
    const __m512i counts = lane_sums(
        _mm512_add_epi8(_mm512_maskz_mov_epi8(dots, one), _mm512_maskz_mov_epi8(minus, _mm512_set1_epi8(16))));
    const __m512i dot_place = lane_sums(_mm512_maskz_mov_epi8(dots, lane_iota));
    const __m512i dot_count = _mm512_and_si512(counts, _mm512_set1_epi64(15));
    bad |= _mm512_cmpgt_epu64_mask(dot_count, _mm512_set1_epi64(1));
    bad |= _mm512_cmpeq_epi64_mask(lane_sums(_mm512_maskz_mov_epi8(digits, one)), zero);
    // The digits' values, those before the dot moved up a byte over it (no dot: nothing
    // before byte 0 moves), then joined as parse_decimal_field does: two, four, eight at a time.
    const __m512i dot_byte = _mm512_shuffle_epi8(dot_place, zero);
    const __m512i from = _mm512_mask_sub_epi8(lane_iota, _mm512_cmple_epu8_mask(lane_iota, dot_byte), lane_iota, one);
    const __m512i moved = _mm512_shuffle_epi8(_mm512_maskz_mov_epi8(digits, values), from);
    const __m512i two =
        _mm512_packs_epi32(_mm512_madd_epi16(_mm512_unpacklo_epi8(moved, zero), _mm512_set1_epi32(0x0001000A)),
                           _mm512_madd_epi16(_mm512_unpackhi_epi8(moved, zero), _mm512_set1_epi32(0x0001000A)));
    const __m512i four = _mm512_madd_epi16(two, _mm512_set1_epi32(0x00010064));
    const __m512i eight = _mm512_madd_epi16(_mm512_packs_epi32(four, four), _mm512_set1_epi32(0x00012710));
    const __m512i mantissa =
        _mm512_add_epi64(_mm512_mul_epu32(eight, _mm512_set1_epi64(100000000)), _mm512_srli_epi64(eight, 32));
    // Over 10^(digits after the dot): 15 - the dot's place in a right-aligned lane.
    const __m512i fraction = _mm512_maskz_sub_epi64(_mm512_cmpeq_epi64_mask(dot_count, _mm512_set1_epi64(1)),
                                                    _mm512_set1_epi64(15), dot_place);
    const __m512d magnitude =
        _mm512_div_pd(_mm512_cvtepu64_pd(mantissa), _mm512_permutex2var_pd(powers_lo, fraction, powers_hi));
    const __m512i sign = _mm512_slli_epi64(_mm512_srli_epi64(counts, 4), 63);
    alignas(64) double lanes[8];
    _mm512_store_pd(lanes, _mm512_castsi512_pd(_mm512_or_si512(_mm512_castpd_si512(magnitude), sign)));
    for (int lane = 0; lane < g.count; ++lane) {
      column[g.slots[static_cast<std::size_t>(lane)]][at] = lanes[2 * lane];
    }
  }
  if (bad != 0) return -1;
  return static_cast<std::ptrdiff_t>(n);
}
#else
std::ptrdiff_t WideLineParser::parse(const char*, const char*, double* const*, std::size_t) const { return -1; }
#endif

}  // namespace triax::io::detail

#if defined(__x86_64__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
