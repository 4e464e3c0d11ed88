// One IMU output, stamped at the END of the interval it covers (t_prev, t].
// Rates form (specific force, angular rate) or increments form (delta-v, delta-theta).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace coopnav::estimator {

struct ImuSample {
  std::int64_t t_gps_ns = 0;
  Eigen::Vector3d specific_force_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_b_radps = Eigen::Vector3d::Zero();
};

// Integrated outputs over (t_prev, t]; the filter divides by the interval it measures itself.
struct ImuIncrement {
  std::int64_t t_gps_ns = 0;
  Eigen::Vector3d delta_v_b_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_theta_b_rad = Eigen::Vector3d::Zero();
};

}  // namespace coopnav::estimator
