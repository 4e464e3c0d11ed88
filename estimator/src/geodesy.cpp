#include "coopnav/estimator/geodesy.hpp"

#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"

namespace coopnav::estimator::geodesy {

Eigen::Matrix3d ecef_jacobian_wrt_geodetic(double lat_rad, double lon_rad, double height_m) {
  // d r_e = C_en * [ (R_M + h) dlat, (R_N + h) cos(lat) dlon, -dh ].
  return core::C_en(lat_rad, lon_rad) * ned_from_geodetic_delta(lat_rad, height_m);
}

Eigen::Matrix3d ned_from_geodetic_delta(double lat_rad, double height_m) {
  const core::earth::Radii r = core::earth::radii_of_curvature(lat_rad);
  return Eigen::Vector3d(r.meridian_m + height_m, (r.transverse_m + height_m) * std::cos(lat_rad), -1.0)
      .asDiagonal();
}

}  // namespace coopnav::estimator::geodesy
