// Earth frames: WGS84 geodetic (lat, lon, h), ECEF (e) and the local north-east-down frame (n).
// The one convention: C_en(lat, lon) takes NED vectors at (lat, lon) to ECEF, r_e = C_en r_n; its
// columns are the north, east and down axes written in ECEF. C_ne = C_en^T takes ECEF to NED.
// Naming rule: core.hpp.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "coopnav/core/earth.hpp"

namespace coopnav::core {

struct Geodetic {
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;  // WGS84, height above the ellipsoid
};

inline Eigen::Matrix3d C_en(double lat_rad, double lon_rad) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const double so = std::sin(lon_rad), co = std::cos(lon_rad);
  Eigen::Matrix3d C;
  C << -sl * co, -so, -cl * co, -sl * so, co, -cl * so, cl, 0.0, -sl;
  return C;
}

inline Eigen::Matrix3d C_ne(double lat_rad, double lon_rad) { return C_en(lat_rad, lon_rad).transpose(); }

inline Eigen::Vector3d ecef_from_geodetic(double lat_rad, double lon_rad, double height_m) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const double rn = earth::radii_of_curvature(lat_rad).transverse_m;
  return {(rn + height_m) * cl * std::cos(lon_rad), (rn + height_m) * cl * std::sin(lon_rad),
          (rn * (1.0 - earth::kEccentricitySq) + height_m) * sl};
}
inline Eigen::Vector3d ecef_from_geodetic(const Geodetic& g) {
  return ecef_from_geodetic(g.lat_rad, g.lon_rad, g.height_m);
}

// The inverse, by the fixed-point iteration on z + e^2 N sin(lat) (as RTKLIB's ecef2pos), carried
// to 1e-9 m: good at every latitude, the poles included.
inline Geodetic geodetic_from_ecef(const Eigen::Vector3d& r_e_m) {
  const double p2 = r_e_m.x() * r_e_m.x() + r_e_m.y() * r_e_m.y();
  if (!(p2 + r_e_m.z() * r_e_m.z() > 0.0)) return {0.0, 0.0, -earth::kSemiMajorAxis_m};  // the centre
  double z = r_e_m.z(), n_m = earth::kSemiMajorAxis_m;
  for (int it = 0; it < 20; ++it) {
    const double sin_lat = z / std::sqrt(p2 + z * z);
    n_m = earth::kSemiMajorAxis_m / std::sqrt(1.0 - earth::kEccentricitySq * sin_lat * sin_lat);
    const double z_next = r_e_m.z() + n_m * earth::kEccentricitySq * sin_lat;
    const bool converged = std::abs(z_next - z) < 1e-9;
    z = z_next;
    if (converged) break;
  }
  Geodetic g;
  g.lat_rad = std::atan2(z, std::sqrt(p2));
  g.lon_rad = p2 > 0.0 ? std::atan2(r_e_m.y(), r_e_m.x()) : 0.0;
  g.height_m = std::sqrt(p2 + z * z) - n_m;
  return g;
}

// r_ned of an ECEF point seen from an origin, and back: r_n = C_ne (r_e - r_origin_e).
inline Eigen::Vector3d ned_from_ecef(const Eigen::Vector3d& r_e_m, const Geodetic& origin) {
  return C_ne(origin.lat_rad, origin.lon_rad) * (r_e_m - ecef_from_geodetic(origin));
}
inline Eigen::Vector3d ecef_from_ned(const Eigen::Vector3d& r_ned_m, const Geodetic& origin) {
  return ecef_from_geodetic(origin) + C_en(origin.lat_rad, origin.lon_rad) * r_ned_m;
}

}  // namespace coopnav::core
