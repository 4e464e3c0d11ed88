// The latitude-dependent Earth terms of one IMU step, computed once (one sin/cos pair and one
// square root) and shared by the mechanization, the error dynamics and the process noise.
#pragma once

#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/estimator/earth.hpp"

namespace coopnav::estimator {

struct LocalEarth {
  double sin_lat = 0.0, cos_lat = 1.0;
  double w2 = 1.0, w = 1.0;  // 1 - e^2 sin^2(lat) and its square root
  double meridian_m = 0.0, transverse_m = 0.0;

  explicit LocalEarth(double lat_rad) : sin_lat(std::sin(lat_rad)), cos_lat(std::cos(lat_rad)) {
    w2 = 1.0 - core::earth::kEccentricitySq * sin_lat * sin_lat;
    w = std::sqrt(w2);
    transverse_m = core::earth::kSemiMajorAxis_m / w;
    meridian_m = core::earth::kSemiMajorAxis_m * (1.0 - core::earth::kEccentricitySq) / (w2 * w);
  }
};

namespace local_earth_detail {
inline constexpr double kGammaEquator_mps2 = 9.7803253359;  // WGS84 normal gravity at the equator
inline constexpr double kSomiglianaK = 0.00193185265241;    // (b gamma_p - a gamma_e) / (a gamma_e)
inline constexpr double kGravityM = 0.00344978650684;       // omega^2 a^2 b / GM
inline constexpr double kNorthPerHeight_per_s2 = -8.08e-9;  // g_north = k h sin(2 lat)
}  // namespace local_earth_detail

// earth::gravity_ned_closed_form_mps2 from the shared terms (same formula, Groves eqs. 2.134-2.139).
inline Eigen::Vector3d gravity_ned_closed_form_mps2(const LocalEarth& e, double height_m) {
  using namespace local_earth_detail;
  const double s2 = e.sin_lat * e.sin_lat;
  const double gamma0 = kGammaEquator_mps2 * (1.0 + kSomiglianaK * s2) / e.w;
  const double a = core::earth::kSemiMajorAxis_m;
  const double k1 =
      2.0 / a * (1.0 + core::earth::kFlattening + kGravityM - 2.0 * core::earth::kFlattening * s2);
  const double down = gamma0 * (1.0 - k1 * height_m + 3.0 * height_m * height_m / (a * a));
  const double north = kNorthPerHeight_per_s2 * height_m * 2.0 * e.sin_lat * e.cos_lat;
  return Eigen::Vector3d(north, 0.0, down);
}

// earth::gravity_gradient_closed_form from the shared terms.
inline earth::GravityGradient gravity_gradient_closed_form(const LocalEarth& e, double height_m) {
  using namespace local_earth_detail;
  const double s = e.sin_lat, c = e.cos_lat, s2 = s * s;
  const double gamma0 = kGammaEquator_mps2 * (1.0 + kSomiglianaK * s2) / e.w;
  const double dgamma0 =
      kGammaEquator_mps2 * (2.0 * kSomiglianaK * s * c / e.w +
                            (1.0 + kSomiglianaK * s2) * core::earth::kEccentricitySq * s * c / (e.w2 * e.w));
  const double a = core::earth::kSemiMajorAxis_m;
  const double k1 =
      2.0 / a * (1.0 + core::earth::kFlattening + kGravityM - 2.0 * core::earth::kFlattening * s2);
  const double dk1 = 2.0 / a * (-4.0 * core::earth::kFlattening * s * c);
  const double factor = 1.0 - k1 * height_m + 3.0 * height_m * height_m / (a * a);
  earth::GravityGradient g;
  g.d_down_d_height_per_s2 = gamma0 * (-k1 + 6.0 * height_m / (a * a));
  g.d_down_d_lat_mps2_per_rad = dgamma0 * factor - gamma0 * dk1 * height_m;
  g.d_north_d_height_per_s2 = kNorthPerHeight_per_s2 * 2.0 * s * c;
  return g;
}

}  // namespace coopnav::estimator
