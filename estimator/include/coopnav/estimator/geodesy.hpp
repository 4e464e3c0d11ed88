// Geodetic derivatives used by the GNSS models. Geodetic <-> ECEF and C_en are core's
// (coopnav/core/frames.hpp).
#pragma once

#include <Eigen/Core>

namespace coopnav::estimator::geodesy {

// d r_ecef / d [lat, lon, h].
Eigen::Matrix3d ecef_jacobian_wrt_geodetic(double lat_rad, double lon_rad, double height_m);

// NED offset (m) of a small geodetic difference at (lat, h): [R_M+h) d lat, (R_N+h) cos lat d lon, -d h].
Eigen::Matrix3d ned_from_geodetic_delta(double lat_rad, double height_m);

}  // namespace coopnav::estimator::geodesy
