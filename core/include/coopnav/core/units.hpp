// Angle units: the one degree constant and the wrap to (-pi, pi]. Naming rule: core.hpp.
#pragma once

#include <cmath>
#include <numbers>

namespace coopnav::core {

inline constexpr double kDeg_rad = std::numbers::pi / 180.0;  // one degree in radians

constexpr double deg_to_rad(double angle_deg) { return angle_deg * kDeg_rad; }
constexpr double rad_to_deg(double angle_rad) { return angle_rad / kDeg_rad; }

// The angle less the nearest multiple of 2 pi, so differences of headings and azimuths are short.
inline double wrap_pi(double angle_rad) { return std::remainder(angle_rad, 2.0 * std::numbers::pi); }

}  // namespace coopnav::core
