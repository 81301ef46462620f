// The spherical-harmonic coefficients of a World Magnetic Model. Internal header.
#pragma once

#include <array>

namespace triax::geo::detail {

struct WmmTerm {
  int n, m;
  double g, h;    // nT at the epoch
  double dg, dh;  // nT per year
};

struct WmmModel {
  double epoch;
  double valid_from, valid_to;  // decimal years
  const char* name;
  std::array<WmmTerm, 90> terms;  // n = 1..12, m = 0..n
};

const WmmModel& wmm2025();

}  // namespace triax::geo::detail
