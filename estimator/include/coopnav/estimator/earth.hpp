// WGS84 Earth model used by the mechanization: radii of curvature, Earth rate and
// normal gravity (GeographicLib's NormalGravity, the paper's WGS84 gravity model).
#pragma once

#include <Eigen/Core>

namespace coopnav::estimator::earth {

constexpr double kSemiMajorAxis_m = 6378137.0;
constexpr double kFlattening = 1.0 / 298.257223563;
constexpr double kEccentricitySq = kFlattening * (2.0 - kFlattening);
constexpr double kRotationRate_radps = 7.292115e-5;  // WGS84 omega_ie

struct Radii {
  double meridian_m = 0.0;    // R_M (north-south), m
  double transverse_m = 0.0;  // R_N (prime vertical, east-west), m
};

Radii radii_of_curvature(double lat_rad);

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

// Earth rotation rate expressed in NED at a latitude.
Eigen::Vector3d earth_rate_ned_radps(double lat_rad);

}  // namespace coopnav::estimator::earth
