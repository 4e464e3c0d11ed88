#include "coopnav/estimator/geodesy.hpp"

#include <cmath>

#include "coopnav/estimator/earth.hpp"

namespace coopnav::estimator::geodesy {

Eigen::Vector3d geodetic_to_ecef(double lat_rad, double lon_rad, double height_m) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const double rn = earth::radii_of_curvature(lat_rad).transverse_m;
  return {(rn + height_m) * cl * std::cos(lon_rad), (rn + height_m) * cl * std::sin(lon_rad),
          (rn * (1.0 - earth::kEccentricitySq) + height_m) * sl};
}

Eigen::Matrix3d C_en(double lat_rad, double lon_rad) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const double so = std::sin(lon_rad), co = std::cos(lon_rad);
  Eigen::Matrix3d C;
  C << -sl * co, -so, -cl * co, -sl * so, co, -cl * so, cl, 0.0, -sl;
  return C;
}

Eigen::Matrix3d ecef_jacobian_wrt_geodetic(double lat_rad, double lon_rad, double height_m) {
  // d r_e = C_en * [ (R_M + h) dlat, (R_N + h) cos(lat) dlon, -dh ].
  return C_en(lat_rad, lon_rad) * ned_from_geodetic_delta(lat_rad, height_m);
}

Eigen::Matrix3d ned_from_geodetic_delta(double lat_rad, double height_m) {
  const earth::Radii r = earth::radii_of_curvature(lat_rad);
  return Eigen::Vector3d(r.meridian_m + height_m, (r.transverse_m + height_m) * std::cos(lat_rad), -1.0)
      .asDiagonal();
}

}  // namespace coopnav::estimator::geodesy
