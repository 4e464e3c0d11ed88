// Loose coupling: GNSS receiver position (geodetic) and NED velocity of the antenna, with the
// antenna lever arm r_antenna_b_m (config) so the rows also touch the attitude error.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/measurement.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

struct PositionVelocityObs {
  std::int64_t t_gps_ns = 0;
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;  // antenna, ellipsoidal height
  Eigen::Matrix3d cov_position_ned_m2 = Eigen::Matrix3d::Identity();
  bool has_velocity = false;
  Eigen::Vector3d v_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_velocity_ned_m2ps2 = Eigen::Matrix3d::Identity() * 0.01;
};

// Residual rows in NED metres (and m/s): position rows first, velocity rows when present.
using PositionVelocityMeasurement = LinearizedMeasurement<Eigen::Dynamic, 6>;

void linearize_position_velocity(const NavState& x, const Eigen::Vector3d& angular_rate_b_radps,
                                 const PositionVelocityObs& obs, const FilterConfig& config,
                                 PositionVelocityMeasurement& out);

}  // namespace coopnav::estimator
