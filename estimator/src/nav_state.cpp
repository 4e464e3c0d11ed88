#include "coopnav/estimator/nav_state.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/core/rotation.hpp"
#include "coopnav/core/units.hpp"

namespace coopnav::estimator {

Eigen::Vector3d euler_321_rad(const Eigen::Quaterniond& q_nb) {
  const Eigen::Matrix3d C = q_nb.toRotationMatrix();  // C_b^n
  const double heading = std::atan2(C(1, 0), C(0, 0));
  const double pitch = -std::asin(std::clamp(C(2, 0), -1.0, 1.0));
  const double roll = std::atan2(C(2, 1), C(2, 2));
  return {heading, pitch, roll};
}

Eigen::Quaterniond q_nb_from_euler_321(double heading_rad, double pitch_rad, double roll_rad) {
  return core::quaternion_from_euler_321(heading_rad, pitch_rad, roll_rad);
}

namespace {
Eigen::Quaterniond quaternion_from_rotation_vector(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}
}  // namespace

NavState inject_error(const NavState& estimate, const ErrorVector& dx) {
  using namespace error_index;
  NavState x = estimate;
  x.lat_rad += dx(kPosition);
  x.lon_rad += dx(kPosition + 1);
  x.height_m += dx(kPosition + 2);
  x.v_ned_mps += dx.segment<3>(kVelocity);
  x.q_nb = (quaternion_from_rotation_vector(dx.segment<3>(kAttitude)) * estimate.q_nb).normalized();
  x.accel_bias_b_mps2 += dx.segment<3>(kAccelBias);
  x.gyro_bias_b_radps += dx.segment<3>(kGyroBias);
  x.clock_bias_m += dx(kClockBias);
  x.clock_drift_mps += dx(kClockDrift);
  return x;
}

ErrorVector error_between(const NavState& truth, const NavState& estimate) {
  using namespace error_index;
  ErrorVector dx;
  dx(kPosition) = truth.lat_rad - estimate.lat_rad;
  dx(kPosition + 1) = core::wrap_pi(truth.lon_rad - estimate.lon_rad);
  dx(kPosition + 2) = truth.height_m - estimate.height_m;
  dx.segment<3>(kVelocity) = truth.v_ned_mps - estimate.v_ned_mps;
  const Eigen::AngleAxisd aa(truth.q_nb * estimate.q_nb.conjugate());
  dx.segment<3>(kAttitude) = aa.angle() * aa.axis();
  dx.segment<3>(kAccelBias) = truth.accel_bias_b_mps2 - estimate.accel_bias_b_mps2;
  dx.segment<3>(kGyroBias) = truth.gyro_bias_b_radps - estimate.gyro_bias_b_radps;
  dx(kClockBias) = truth.clock_bias_m - estimate.clock_bias_m;
  dx(kClockDrift) = truth.clock_drift_mps - estimate.clock_drift_mps;
  return dx;
}

bool is_finite(const NavState& x) {
  return std::isfinite(x.lat_rad) && std::isfinite(x.lon_rad) && std::isfinite(x.height_m) &&
         x.v_ned_mps.allFinite() && x.q_nb.coeffs().allFinite() && x.accel_bias_b_mps2.allFinite() &&
         x.gyro_bias_b_radps.allFinite() && std::isfinite(x.clock_bias_m) && std::isfinite(x.clock_drift_mps);
}

}  // namespace coopnav::estimator
