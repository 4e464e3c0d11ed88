#include "coopnav/estimator/earth.hpp"

#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <numbers>

#include "local_earth.hpp"

namespace coopnav::estimator::earth {

Radii radii_of_curvature(double lat_rad) {
  const double s = std::sin(lat_rad);
  const double w2 = 1.0 - kEccentricitySq * s * s;
  const double w = std::sqrt(w2);
  Radii r;
  r.transverse_m = kSemiMajorAxis_m / w;
  r.meridian_m = kSemiMajorAxis_m * (1.0 - kEccentricitySq) / (w2 * w);
  return r;
}

Eigen::Vector3d gravity_ned_mps2(double lat_rad, double height_m) {
  // Gravity() gives the normal's components in a local frame: y north, z up.
  static const GeographicLib::NormalGravity& model = GeographicLib::NormalGravity::WGS84();
  double gamma_north = 0.0, gamma_up = 0.0;
  model.Gravity(lat_rad * 180.0 / std::numbers::pi, height_m, gamma_north, gamma_up);
  return Eigen::Vector3d(gamma_north, 0.0, -gamma_up);
}

Eigen::Vector3d gravity_ned_closed_form_mps2(double lat_rad, double height_m) {
  return estimator::gravity_ned_closed_form_mps2(LocalEarth(lat_rad), height_m);
}

GravityGradient gravity_gradient_closed_form(double lat_rad, double height_m) {
  return estimator::gravity_gradient_closed_form(LocalEarth(lat_rad), height_m);
}

Eigen::Vector3d earth_rate_ned_radps(double lat_rad) {
  return Eigen::Vector3d(kRotationRate_radps * std::cos(lat_rad), 0.0,
                         -kRotationRate_radps * std::sin(lat_rad));
}

}  // namespace coopnav::estimator::earth
