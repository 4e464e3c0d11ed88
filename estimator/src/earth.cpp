#include "coopnav/estimator/earth.hpp"

#include <GeographicLib/NormalGravity.hpp>

#include "coopnav/core/units.hpp"
#include "local_earth.hpp"

namespace coopnav::estimator::earth {

Eigen::Vector3d gravity_ned_mps2(double lat_rad, double height_m) {
  // Gravity() gives the normal's components in a local frame: y north, z up.
  static const GeographicLib::NormalGravity& model = GeographicLib::NormalGravity::WGS84();
  double gamma_north = 0.0, gamma_up = 0.0;
  model.Gravity(core::rad_to_deg(lat_rad), height_m, gamma_north, gamma_up);
  return Eigen::Vector3d(gamma_north, 0.0, -gamma_up);
}

Eigen::Vector3d gravity_ned_closed_form_mps2(double lat_rad, double height_m) {
  return estimator::gravity_ned_closed_form_mps2(LocalEarth(lat_rad), height_m);
}

GravityGradient gravity_gradient_closed_form(double lat_rad, double height_m) {
  return estimator::gravity_gradient_closed_form(LocalEarth(lat_rad), height_m);
}

}  // namespace coopnav::estimator::earth
