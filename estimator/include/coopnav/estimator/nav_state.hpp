// The chief's nominal navigation state, its 3-2-1 Euler angles, and how an error
// state (error_state.hpp) moves a nominal state: injection and difference.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "coopnav/estimator/error_state.hpp"

namespace coopnav::estimator {

struct NavState {
  std::int64_t t_gps_ns = 0;
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;  // WGS84 geodetic, ellipsoidal height
  Eigen::Vector3d v_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  // rotates body vectors into NED (C_b^n)
  Eigen::Vector3d accel_bias_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_b_radps = Eigen::Vector3d::Zero();
  double clock_bias_m = 0.0;
  double clock_drift_mps = 0.0;
};

// [heading, pitch, roll] of C_b^n = Rz(heading) Ry(pitch) Rx(roll) (3-2-1 from NED to body).
Eigen::Vector3d euler_321_rad(const Eigen::Quaterniond& q_nb);
Eigen::Quaterniond q_nb_from_euler_321(double heading_rad, double pitch_rad, double roll_rad);

// x_true = x_est (+) dx: positions, velocities, biases add; C_b^n(true) = exp([rho x]) C_b^n(est).
NavState inject_error(const NavState& estimate, const ErrorVector& dx);

// dx = truth (-) estimate, the inverse of inject_error (longitude difference wrapped to [-pi, pi)).
ErrorVector error_between(const NavState& truth, const NavState& estimate);

bool is_finite(const NavState& x);

}  // namespace coopnav::estimator
