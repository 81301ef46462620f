// The median step between timestamps fed in order: the rate a recording is taken to have,
// robust to dropped samples and jitter. Exact, in little memory for a clock's stamps: the
// steps are counted by value while they take at most 2^16 values (a clock ticking in whole
// microseconds, a rate printed in seconds), and only a jittery clock's are kept one by one,
// in 4 bytes each while every step fits in 32 bits of nanoseconds (4.29 s).
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace triax::io {

class MedianStep {
 public:
  void add(std::int64_t t_ns);
  std::size_t steps() const { return steps_; }
  // The median of the steps (the upper one of an even count); 0 without a step.
  std::int64_t median();

 private:
  void keep_one_by_one();
  void keep(std::int64_t step);

  bool started_ = false;
  std::int64_t last_ = 0;
  std::size_t steps_ = 0;
  std::unordered_map<std::int64_t, std::size_t> counts_;  // while few values
  std::int64_t cached_step_ = 0;
  std::size_t* cached_count_ = nullptr;
  bool one_by_one_ = false;
  std::vector<std::uint32_t> narrow_;  // one by one, while every step fits
  std::vector<std::int64_t> wide_;     // one by one, once one did not
};

}  // namespace triax::io
