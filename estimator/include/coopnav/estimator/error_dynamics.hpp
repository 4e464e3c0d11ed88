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
                                        const Eigen::Vector3d& angular_rate_b_radps, const FilterConfig& config);

// Discrete process noise over dt_s (diagonal blocks plus the clock's 2x2 block).
ErrorCovariance discrete_process_noise(const NavState& x, const FilterConfig& config, double dt_s);

}  // namespace coopnav::estimator
