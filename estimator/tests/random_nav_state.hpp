// A random navigation state for the estimator tests: latitudes to 70 deg, any longitude and
// heading, moderate tilt, airliner-scale velocities, biases and clock states of the Table 1 grade's order.
#pragma once

#include <numbers>
#include <random>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator::testing {

inline NavState random_nav_state(std::mt19937& rng) {
  using core::kDeg_rad;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NavState x;
  x.lat_rad = 70.0 * kDeg_rad * u(rng);
  x.lon_rad = std::numbers::pi * u(rng);
  x.height_m = 500.0 + 400.0 * u(rng);
  x.v_ned_mps = Eigen::Vector3d(30.0 * u(rng), 30.0 * u(rng), 3.0 * u(rng));
  x.q_nb = q_nb_from_euler_321(std::numbers::pi * u(rng), 0.4 * u(rng), 0.6 * u(rng));
  x.accel_bias_b_mps2 = 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  x.gyro_bias_b_radps = 1e-3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  x.clock_bias_m = 1e4 * u(rng);
  x.clock_drift_mps = 10.0 * u(rng);
  return x;
}

}  // namespace coopnav::estimator::testing
