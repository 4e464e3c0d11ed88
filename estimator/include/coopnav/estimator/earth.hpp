// WGS84 normal gravity used by the mechanization (GeographicLib's NormalGravity, the paper's WGS84
// gravity model, and a closed form of it). The ellipsoid, the Earth rate and the radii of curvature
// are core's (coopnav/core/earth.hpp).
#pragma once

#include <Eigen/Core>

#include "coopnav/core/earth.hpp"

namespace coopnav::estimator::earth {

// Normal gravity (gravitation plus centrifugal) in NED at latitude and ellipsoidal
// height; the north component is the small deflection of the normal.
Eigen::Vector3d gravity_ned_mps2(double lat_rad, double height_m);

// The same normal gravity in closed form, cheap enough for every IMU step: Somigliana's formula
// on the ellipsoid with the second-order free-air height correction and the small northward
// component above the ellipsoid (Groves, Principles of GNSS, Inertial and Multisensor Integrated
// Navigation, eqs. 2.134-2.139). Agrees with gravity_ned_mps2 to 1e-6 m/s^2 below 10 km.
Eigen::Vector3d gravity_ned_closed_form_mps2(double lat_rad, double height_m);

// d g_down / d h and d g_down / d lat of the closed form (used by the error dynamics).
struct GravityGradient {
  double d_down_d_height_per_s2 = 0.0;
  double d_down_d_lat_mps2_per_rad = 0.0;
  double d_north_d_height_per_s2 = 0.0;
};
GravityGradient gravity_gradient_closed_form(double lat_rad, double height_m);

}  // namespace coopnav::estimator::earth
