#include "px4_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <array>
#include <cmath>

namespace triax::io::detail {
namespace {

// Roll, pitch, yaw in degrees of each enum Rotation value, in order (0 = ROTATION_NONE).
constexpr std::array<std::array<int, 3>, 48> kRotations{{
    {0, 0, 0},     {0, 0, 45},    {0, 0, 90},    {0, 0, 135},   {0, 0, 180},   {0, 0, 225},   {0, 0, 270},
    {0, 0, 315},   {180, 0, 0},   {180, 0, 45},  {180, 0, 90},  {180, 0, 135}, {0, 180, 0},   {180, 0, 225},
    {180, 0, 270}, {180, 0, 315}, {90, 0, 0},    {90, 0, 45},   {90, 0, 90},   {90, 0, 135},  {270, 0, 0},
    {270, 0, 45},  {270, 0, 90},  {270, 0, 135}, {0, 90, 0},    {0, 270, 0},   {0, 180, 90},  {0, 180, 270},
    {90, 90, 0},   {180, 90, 0},  {270, 90, 0},  {90, 180, 0},  {270, 180, 0}, {90, 270, 0},  {180, 270, 0},
    {270, 270, 0}, {90, 180, 90}, {90, 0, 270},  {90, 68, 293}, {0, 315, 0},   {90, 315, 0},  {270, 0, 180},
    {270, 0, 270}, {0, 90, 180},  {0, 9, 180},   {0, 45, 0},    {270, 0, 225}, {270, 0, 315},
}};

Eigen::Matrix3d euler_321(double roll_deg, double pitch_deg, double yaw_deg) {
  const double k = M_PI / 180;
  return (Eigen::AngleAxisd(yaw_deg * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

Eigen::Vector3d Px4MagCorrection::raw(const Eigen::Vector3d& y) const {
  return scale.inverse() * (rotation.transpose() * y) + offset;
}

std::optional<Eigen::Matrix3d> px4_rotation(int rotation) {
  if (rotation < 0 || rotation >= static_cast<int>(kRotations.size())) return std::nullopt;
  const auto& r = kRotations[static_cast<std::size_t>(rotation)];
  return euler_321(r[0], r[1], r[2]);
}

std::optional<Px4MagCorrection> px4_mag_correction(const ParameterLookup& parameter,
                                                   std::optional<std::uint32_t> device_id, std::string* why) {
  std::optional<double> id;
  if (device_id) {
    id = *device_id;
  } else {
    id = parameter("CAL_MAG_PRIME");
    if (!id || *id == 0) {
      *why = "the topic has no device id and the log no CAL_MAG_PRIME";
      return std::nullopt;
    }
  }
  for (int n = 0; n < 4; ++n) {
    const auto slot_id = parameter(fmt::format("CAL_MAG{}_ID", n));
    if (!slot_id || *slot_id != *id) continue;
    const auto p = [&](const char* what, char axis, double fallback) {
      return parameter(fmt::format("CAL_MAG{}_{}{}", n, axis, what)).value_or(fallback);
    };
    Px4MagCorrection c;
    c.slot = n;
    c.device_id = static_cast<std::uint32_t>(*slot_id);
    for (int a = 0; a < 3; ++a) {
      const char axis = "XYZ"[a];
      c.offset[a] = p("OFF", axis, 0.0);
      c.scale(a, a) = p("SCALE", axis, 1.0);
      if (p("COMP", axis, 0.0) != 0.0 && parameter("CAL_MAG_COMP_TYP").value_or(0) != 0) {
        *why = fmt::format(
            "CAL_MAG{}_*COMP and CAL_MAG_COMP_TYP: PX4 compensated the power, which the parameters "
            "do not give",
            n);
        return std::nullopt;
      }
    }
    const Eigen::Vector3d off(p("ODIAG", 'X', 0.0), p("ODIAG", 'Y', 0.0), p("ODIAG", 'Z', 0.0));
    c.scale(0, 1) = c.scale(1, 0) = off[0];
    c.scale(0, 2) = c.scale(2, 0) = off[1];
    c.scale(1, 2) = c.scale(2, 1) = off[2];
    if (!(std::abs(c.scale.determinant()) > 1e-9)) {
      *why = fmt::format("CAL_MAG{}'s scale matrix is singular", n);
      return std::nullopt;
    }
    const int own = static_cast<int>(parameter(fmt::format("CAL_MAG{}_ROT", n)).value_or(-1));
    const int rotation = own >= 0 ? own : static_cast<int>(parameter("SENS_BOARD_ROT").value_or(0));
    const auto r = px4_rotation(rotation);
    if (!r) {
      *why = fmt::format("rotation {} is not one of PX4's", rotation);
      return std::nullopt;
    }
    const Eigen::Matrix3d level =
        euler_321(parameter("SENS_BOARD_X_OFF").value_or(0), parameter("SENS_BOARD_Y_OFF").value_or(0),
                  parameter("SENS_BOARD_Z_OFF").value_or(0));
    c.rotation = level * *r;
    return c;
  }
  *why = fmt::format("no CAL_MAGn_ID holds device {}", static_cast<std::uint64_t>(*id));
  return std::nullopt;
}

}  // namespace triax::io::detail
