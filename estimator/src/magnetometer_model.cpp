#include "coopnav/estimator/magnetometer_model.hpp"

#include <cmath>

#include "coopnav/core/units.hpp"

namespace coopnav::estimator {

MagnetometerMeasurement linearize_magnetometer_heading(const NavState& x, double magnetic_heading_rad,
                                                       double sigma_rad, const FilterConfig& config) {
  // heading = atan2(c1(e), c1(n)) with c1 = C_b^n e1; C_b^n(true) = (I + [rho x]) C_b^n gives
  // d c1 = rho x c1, hence the row below (level body: [0 0 1]).
  const Eigen::Vector3d c1 = x.q_nb * Eigen::Vector3d::UnitX();
  const double horizontal_sq = c1.x() * c1.x() + c1.y() * c1.y();
  MagnetometerMeasurement m;
  m.H.setZero();
  const double heading = std::atan2(c1.y(), c1.x());
  m.residual(0) = core::wrap_pi(magnetic_heading_rad + config.magnetic_declination_rad - heading);
  if (horizontal_sq > 1e-12) {
    m.H(0, error_index::kAttitude) = -c1.x() * c1.z() / horizontal_sq;
    m.H(0, error_index::kAttitude + 1) = -c1.y() * c1.z() / horizontal_sq;
    m.H(0, error_index::kAttitude + 2) = 1.0;
  }
  m.R(0, 0) = sigma_rad * sigma_rad;
  return m;
}

}  // namespace coopnav::estimator
