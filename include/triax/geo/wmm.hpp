// The Earth's main field from the World Magnetic Model 2025 (shipped with triax: it is
// public domain), for --field-from-wmm: the field strength a magnetometer should read
// at a place and date, and its inclination (dip) and declination.
//
// The model (WMM2025 technical report): the potential's Schmidt semi-normalised
// spherical harmonics to degree 12 at geocentric spherical coordinates, the
// coefficients moved linearly in time from the 2025.0 epoch, the vector rotated from
// geocentric to geodetic north/east/down.
#pragma once

#include <string>

#include "triax/core/expected.hpp"

namespace triax::geo {

struct GeomagneticField {
  double north_nT = 0, east_nT = 0, down_nT = 0;
  double total_nT = 0;         // F
  double inclination_deg = 0;  // dip, positive down
  double declination_deg = 0;  // east of true north
};

// Latitude and longitude in degrees (geodetic, WGS84), height in km above the
// ellipsoid, date as a decimal year. An Error outside the model's validity
// (2024-11-13..2029-11-13) or for a place off the Earth.
Expected<GeomagneticField> wmm_field(double latitude_deg, double longitude_deg, double height_km, double decimal_year);

// "2026-12-13" or "2026.95" as a decimal year (day of year - 1 over the year's days).
Expected<double> decimal_year(const std::string& date);

}  // namespace triax::geo
