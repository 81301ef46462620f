#include "triax/geo/wmm.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>

#include "wmm_coefficients.hpp"

namespace triax::geo {
namespace {

constexpr int kDegree = 12;
constexpr double kPi = 3.14159265358979323846;
constexpr double kReferenceRadius = 6371.2;  // km, the model's
constexpr double kWgs84A = 6378.137;         // km
constexpr double kWgs84F = 1 / 298.257223563;

using Table = std::array<std::array<double, kDegree + 1>, kDegree + 1>;

// Schmidt semi-normalised P_nm(cos theta) and dP_nm/dtheta, by the Gauss-normalised
// recursion then the Schmidt factors.
void legendre(double theta, Table& P, Table& dP) {
  const double c = std::cos(theta), s = std::sin(theta);
  P = {};
  dP = {};
  P[0][0] = 1;
  for (int n = 1; n <= kDegree; ++n) {
    for (int m = 0; m <= n; ++m) {
      if (m == n) {
        P[n][m] = s * P[n - 1][m - 1];
        dP[n][m] = s * dP[n - 1][m - 1] + c * P[n - 1][m - 1];
      } else {
        const double k = n >= 2 ? ((n - 1.0) * (n - 1.0) - m * m) / ((2.0 * n - 1) * (2.0 * n - 3)) : 0.0;
        P[n][m] = c * P[n - 1][m] - (n >= 2 ? k * P[n - 2][m] : 0.0);
        dP[n][m] = c * dP[n - 1][m] - s * P[n - 1][m] - (n >= 2 ? k * dP[n - 2][m] : 0.0);
      }
    }
  }
  Table S{};
  S[0][0] = 1;
  for (int n = 1; n <= kDegree; ++n) {
    S[n][0] = S[n - 1][0] * (2.0 * n - 1) / n;
    for (int m = 1; m <= n; ++m) S[n][m] = S[n][m - 1] * std::sqrt((n - m + 1.0) * (m == 1 ? 2 : 1) / (n + m));
  }
  for (int n = 1; n <= kDegree; ++n) {
    for (int m = 0; m <= n; ++m) {
      P[n][m] *= S[n][m];
      dP[n][m] *= S[n][m];
    }
  }
}

}  // namespace

Expected<GeomagneticField> wmm_field(double latitude_deg, double longitude_deg, double height_km, double decimal_year) {
  const detail::WmmModel& model = detail::wmm2025();
  if (!(decimal_year >= model.valid_from && decimal_year <= model.valid_to)) {
    return Error{fmt::format("{} is valid from {:.4f} to {:.4f} (2024-11-13 to 2029-11-13), not at {:.4f}", model.name,
                             model.valid_from, model.valid_to, decimal_year)};
  }
  if (!(std::abs(latitude_deg) <= 90) || !std::isfinite(longitude_deg) || !(height_km > -10 && height_km < 1000)) {
    return Error{
        fmt::format("latitude {} deg, longitude {} deg, height {} km: expected |lat| <= 90 and a height of "
                    "-10..1000 km",
                    latitude_deg, longitude_deg, height_km)};
  }
  // Geodetic to geocentric spherical.
  const double phi = latitude_deg * kPi / 180, lambda = longitude_deg * kPi / 180;
  const double e2 = kWgs84F * (2 - kWgs84F);
  const double rc = kWgs84A / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  const double p = (rc + height_km) * std::cos(phi), z = (rc * (1 - e2) + height_km) * std::sin(phi);
  const double r = std::hypot(p, z);
  const double phi_c = std::asin(z / r);
  const double theta = kPi / 2 - phi_c;

  Table P, dP;
  legendre(theta, P, dP);
  const double dt = decimal_year - model.epoch;
  double north = 0, east = 0, down = 0;
  for (const auto& t : model.terms) {
    const double g = t.g + dt * t.dg, h = t.h + dt * t.dh;
    const double radial = std::pow(kReferenceRadius / r, t.n + 2);
    const double cm = std::cos(t.m * lambda), sm = std::sin(t.m * lambda);
    north += radial * (g * cm + h * sm) * dP[t.n][t.m];
    east += radial * t.m * (g * sm - h * cm) * P[t.n][t.m];
    down -= radial * (t.n + 1) * (g * cm + h * sm) * P[t.n][t.m];
  }
  // At the poles sin(theta) = 0: the east term's P_nm / sin(theta) has a finite limit,
  // which a latitude a hair away gives to well below a nanotesla.
  const double st = std::max(std::sin(theta), 1e-10);
  east /= st;
  // Geocentric to geodetic north and down.
  const double psi = phi_c - phi;
  GeomagneticField f;
  f.north_nT = north * std::cos(psi) - down * std::sin(psi);
  f.east_nT = east;
  f.down_nT = north * std::sin(psi) + down * std::cos(psi);
  const double horizontal = std::hypot(f.north_nT, f.east_nT);
  f.total_nT = std::hypot(horizontal, f.down_nT);
  f.inclination_deg = std::atan2(f.down_nT, horizontal) * 180 / kPi;
  f.declination_deg = std::atan2(f.east_nT, f.north_nT) * 180 / kPi;
  return f;
}

Expected<double> decimal_year(const std::string& date) {
  int y = 0, mo = 0, d = 0;
  if (std::sscanf(date.c_str(), "%d-%d-%d", &y, &mo, &d) == 3 && date.size() == 10) {
    static const int days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    if (mo < 1 || mo > 12 || d < 1 || d > days[mo - 1] + (mo == 2 && leap ? 1 : 0)) {
      return Error{fmt::format("date \"{}\": no such day", date)};
    }
    int day_of_year = d;
    for (int k = 0; k < mo - 1; ++k) day_of_year += days[k] + (k == 1 && leap ? 1 : 0);
    return y + (day_of_year - 1.0) / (leap ? 366 : 365);
  }
  double value = 0;
  const auto [end, ec] = std::from_chars(date.data(), date.data() + date.size(), value);
  if (ec != std::errc() || end != date.data() + date.size()) {
    return Error{fmt::format("date \"{}\": expected YYYY-MM-DD or a decimal year such as 2026.95", date)};
  }
  return value;
}

}  // namespace triax::geo
