// Overlapping Allan sums of averaging factors too long to hold their phase history, from
// sequential read cursors over samples that can be read again (a .npy file).
//
// A factor m needs S_i, S_{i+m} and S_{i+2m} together (allan.hpp); holding the 2 m values
// between them is what made the memory grow with N. Instead each phase value is made again
// where it is needed: a cursor starts at the checkpoint below its first index (the S_j a
// first pass left every OverlappingAllan::kCheckpointEvery samples) and adds the samples on
// exactly as that pass did, so its S_j are the first pass's to the last bit. One cursor
// gives S_i for every factor, two more per factor give S_{i+m} and S_{i+2m}, a tile at a
// time: memory is a few tiles, whatever N is; time is about (2 F + 1) N sample reads.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "triax/core/expected.hpp"

namespace triax {

// Samples of every channel for rows [first, first + rows): channels[c][r].
using SampleRows =
    std::function<Status(std::size_t first, std::size_t rows, std::vector<std::vector<double>>& channels)>;

// How the first pass made a channel's phase: S_{j+1} = S_j + (y_j - offset), and S_j at
// every multiple of `every`.
struct ChannelPhase {
  double offset = 0.0;
  std::vector<double> checkpoints;
};

struct LongFactorOptions {
  std::size_t every = 0;  // the checkpoints' spacing
  int threads = 1;        // groups of factors, each with its own cursors and its own reader
  std::function<void(std::size_t done, std::size_t total)> progress;  // from the calling thread
};

// sums[k][c] = sum_{i < n_k} (S_{i+2m} - 2 S_{i+m} + S_i)^2 of channel c, n_k = samples + 1 - 2 m_k
// (every factor at most (samples - 1) / 2). `open_rows` gives each thread its own reader.
Expected<std::vector<std::vector<double>>> long_factor_sums(const std::vector<std::size_t>& factors,
                                                            std::size_t samples,
                                                            const std::vector<ChannelPhase>& channels,
                                                            const std::function<Expected<SampleRows>()>& open_rows,
                                                            const LongFactorOptions& options);

}  // namespace triax
