// WGS84 geodetic <-> ECEF conversions and the NED <-> ECEF rotation used by the GNSS models.
#pragma once

#include <Eigen/Core>

namespace coopnav::estimator::geodesy {

Eigen::Vector3d geodetic_to_ecef(double lat_rad, double lon_rad, double height_m);

// C_n^e: rotates NED vectors at (lat, lon) into ECEF.
Eigen::Matrix3d C_en(double lat_rad, double lon_rad);

// d r_ecef / d [lat, lon, h].
Eigen::Matrix3d ecef_jacobian_wrt_geodetic(double lat_rad, double lon_rad, double height_m);

// NED offset (m) of a small geodetic difference at (lat, h): [R_M+h) d lat, (R_N+h) cos lat d lon, -d h].
Eigen::Matrix3d ned_from_geodetic_delta(double lat_rad, double height_m);

}  // namespace coopnav::estimator::geodesy
