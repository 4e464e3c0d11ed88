// The WGS84 ellipsoid, the Earth's rotation rate and the speed of light: the one set of Earth
// constants of coopnav, with the radii of curvature and the Earth rate in NED that follow from
// them. Normal gravity is the estimator's (coopnav/estimator/earth.hpp). Naming rule: core.hpp.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace coopnav::core::earth {

inline constexpr double kSemiMajorAxis_m = 6378137.0;       // WGS84 a
inline constexpr double kFlattening = 1.0 / 298.257223563;  // WGS84 f
inline constexpr double kEccentricitySq = kFlattening * (2.0 - kFlattening);
// omega_ie as IS-GPS-200 gives it (7.2921151467e-5 rad/s), the value behind the broadcast orbits,
// RTKLIB's OMGE and every Sagnac term here; WGS84's defining 7.292115e-5 is 1.5e-12 rad/s smaller.
inline constexpr double kRotationRate_radps = 7.2921151467e-5;
inline constexpr double kSpeedOfLight_mps = 299792458.0;

struct Radii {
  double meridian_m = 0.0;    // R_M (north-south), m
  double transverse_m = 0.0;  // R_N (prime vertical, east-west), m
};

inline Radii radii_of_curvature(double lat_rad) {
  const double s = std::sin(lat_rad);
  const double w2 = 1.0 - kEccentricitySq * s * s;
  const double w = std::sqrt(w2);
  Radii r;
  r.transverse_m = kSemiMajorAxis_m / w;
  r.meridian_m = kSemiMajorAxis_m * (1.0 - kEccentricitySq) / (w2 * w);
  return r;
}

// omega_ie in NED at a latitude: (Omega cos lat, 0, -Omega sin lat).
inline Eigen::Vector3d earth_rate_ned_radps(double lat_rad) {
  return Eigen::Vector3d(kRotationRate_radps * std::cos(lat_rad), 0.0,
                         -kRotationRate_radps * std::sin(lat_rad));
}

}  // namespace coopnav::core::earth
