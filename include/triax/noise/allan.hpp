// Overlapping Allan deviation, streamed.
//
// For rate-like samples y_k (a gyroscope in rad/s, an accelerometer in m/s^2) and an
// averaging factor m, with phase S_j = sum_{k<j} y_k (S_0 = 0, j = 0..N):
//
//   sigma^2(m) = 1 / (2 n m^2) sum_{i=0}^{n-1} (S_{i+2m} - 2 S_{i+m} + S_i)^2,   n = N + 1 - 2m,
//
// at tau = m / rate. This is allantools' oadev (frequency2phase then calc_adev_phase
// with stride 1) term for term; the sample interval cancels, so sigma is in y's unit.
// A constant taken off y first (its first sample) leaves every term unchanged and keeps
// S small. Memory: the phase values some factor still needs, kept in blocks of 2^18 (2 MiB,
// on huge pages where the kernel gives them: a fault per block, not per 4 KiB): the last
// 2 m_max + 2^18 of them or so once every factor has started, whatever N is.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

namespace triax {

// Log-spaced averaging factors 1 <= m <= (n_samples - 1) / 2 (so at least two pairs),
// `per_decade` per decade, duplicates removed; `max_factor` > 0 caps them.
std::vector<std::size_t> averaging_factors(std::size_t n_samples, int per_decade, std::size_t max_factor = 0);

// allantools' spacings, for comparing at the same tau: octave 1, 2, 4, 8, ...; decade 1, 2, 4,
// 10, 20, 40, ...; all 1, 2, 3, ... (cost: N per factor). Capped as above.
enum class TauSpacing { per_decade, octave, decade, all };
std::vector<std::size_t> averaging_factors(std::size_t n_samples, TauSpacing spacing, int per_decade,
                                           std::size_t max_factor = 0);

// The factors of a spacing for a length learnt only at the end (a text file's): see
// OverlappingAllan(FactorRule).
struct FactorRule {
  TauSpacing spacing = TauSpacing::per_decade;
  int per_decade = 10;
  std::size_t max_factor = 0;  // 0: no cap, and then every phase value is kept to the end
};

class OverlappingAllan {
 public:
  // `threads`: 0 for both cores on long inputs, else that many.
  explicit OverlappingAllan(std::vector<std::size_t> factors, int threads = 0);
  // Every factor `rule` gives for the samples seen, each started as the samples reach 2 m;
  // result() holds those of averaging_factors(samples(), rule...), equal to the last bit to
  // what the factor list of that length gives.
  explicit OverlappingAllan(FactorRule rule, int threads = 0);

  void add(const double* y, std::size_t count);
  void add(const float* y, std::size_t count);

  std::size_t samples() const { return samples_; }
  // Phase values held now (whole blocks): what the memory bound is about.
  std::size_t phase_values_held() const { return blocks_.size() * kBlock; }
  const std::vector<std::size_t>& factors() const { return factors_; }

  // What re-creates any phase value exactly from the samples (allan_long_factors.hpp):
  // S_j for j = 0, kCheckpointEvery, 2 kCheckpointEvery, ... up to samples(), and the
  // constant taken off every sample. S_{j+1} = S_j + (y_j - offset()).
  static constexpr std::size_t kCheckpointEvery = std::size_t{1} << 18;
  const std::vector<double>& checkpoints() const { return checkpoints_; }
  double offset() const { return offset_; }

  struct Result {
    std::vector<std::size_t> factors;
    std::vector<double> deviation;   // 0 where fewer than two pairs were seen
    std::vector<std::size_t> pairs;  // n per factor
  };
  // Sums what is pending; more samples may follow.
  Result result();

  // sqrt(sum / (2 n)) / m, 0 with fewer than two pairs: a factor's deviation from its sum.
  static double deviation(double sum, std::size_t pairs, std::size_t m);

 private:
  template <class T>
  void add_any(const T* y, std::size_t count);
  void flush();                                        // process the pending phase values
  void accumulate(std::size_t k, std::size_t last_i);  // factor k, pairs up to last_i
  void add_rule_factors();                             // those the samples now reach
  void release_unneeded();                             // blocks of phase no factor reads again
  double* phase_at(std::size_t j) { return blocks_[j / kBlock - first_block_].get() + j % kBlock; }

  struct FreeBlock {
    void operator()(double* p) const { std::free(p); }
  };
  using Block = std::unique_ptr<double[], FreeBlock>;
  Block new_block();  // a released one again, or fresh memory (not yet touched)

  static constexpr std::size_t kBlock = kCheckpointEvery;
  static constexpr std::size_t kFlush = std::size_t{1} << 16;  // phase values between sums
  std::vector<std::size_t> factors_;
  std::optional<FactorRule> rule_;
  std::vector<double> sums_;
  std::vector<std::size_t> next_pair_;  // first pair index i not yet summed, per factor
  std::deque<Block> blocks_;            // S_j in block j / kBlock, from first_block_ on
  std::vector<Block> spare_;            // released blocks, faulted in already
  std::vector<double> checkpoints_;
  std::size_t first_block_ = 0;
  std::size_t samples_ = 0;  // y values seen; phase values are samples_ + 1
  std::size_t pending_ = 0;  // phase values written since the last flush
  double offset_ = 0.0;
  double phase_ = 0.0;
  int threads_;
};

}  // namespace triax
