// Linearized error dynamics d(dx)/dt = F dx + G w of the mechanization (mechanization.hpp) and
// its discretization Phi = I + F dt, Q_d from VRW, ARW, Gauss-Markov biases and the clock model.
#pragma once

#include <Eigen/Core>

#include "coopnav/estimator/error_state.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

// Continuous-time F at the estimate, with bias-corrected sensor values.
ErrorCovariance error_dynamics_jacobian(const NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                                        const Eigen::Vector3d& angular_rate_b_radps,
                                        const FilterConfig& config);

// The non-zero terms of the discrete process noise over dt (diagonal blocks, the position-velocity
// cross terms of integrated white acceleration, and the clock's 2x2 block).
struct ProcessNoiseTerms {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();           // geodetic units
  Eigen::Vector3d position_velocity = Eigen::Vector3d::Zero();  // geodetic x m/s
  double velocity = 0.0, attitude = 0.0, accel_bias = 0.0, gyro_bias = 0.0;
  double clock_bias = 0.0, clock_bias_drift = 0.0, clock_drift = 0.0;
};
ProcessNoiseTerms process_noise_terms(const NavState& x, const FilterConfig& config, double dt_s);
void add_process_noise(const ProcessNoiseTerms& q, ErrorCovariance& P);

// Discrete process noise over dt_s as a full matrix (the same terms).
ErrorCovariance discrete_process_noise(const NavState& x, const FilterConfig& config, double dt_s);

}  // namespace coopnav::estimator
