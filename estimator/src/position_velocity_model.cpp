#include "coopnav/estimator/position_velocity_model.hpp"

#include <cmath>

#include "coopnav/core/rotation.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/geodesy.hpp"

namespace coopnav::estimator {

void linearize_position_velocity(const NavState& x, const Eigen::Vector3d& w_ib_b,
                                 const PositionVelocityObs& obs, const FilterConfig& config,
                                 PositionVelocityMeasurement& out) {
  using namespace error_index;
  const int rows = obs.has_velocity ? 6 : 3;
  out.residual.resize(rows);
  out.H.setZero(rows, kErrorStateDim);
  out.R.setZero(rows, rows);
  const Eigen::Matrix3d D = geodesy::ned_from_geodetic_delta(x.lat_rad, x.height_m);
  const Eigen::Vector3d lever_n = x.q_nb * config.r_antenna_b_m;
  const Eigen::Vector3d d_geo(obs.lat_rad - x.lat_rad, core::wrap_pi(obs.lon_rad - x.lon_rad),
                              obs.height_m - x.height_m);
  // Antenna = IMU + C_b^n l; with C_b^n(true) = (I + [rho x]) C_b^n: d(antenna) = D dp - [C_b^n l x] rho.
  out.residual.head<3>() = D * d_geo - lever_n;
  out.H.block<3, 3>(0, kPosition) = D;
  out.H.block<3, 3>(0, kAttitude) = -core::skew(lever_n);
  out.R.topLeftCorner<3, 3>() = obs.cov_position_ned_m2;
  if (obs.has_velocity) {
    const Eigen::Vector3d lever_rate_n = x.q_nb * w_ib_b.cross(config.r_antenna_b_m);
    out.residual.tail<3>() = obs.v_ned_mps - x.v_ned_mps - lever_rate_n;
    out.H.block<3, 3>(3, kVelocity).setIdentity();
    out.H.block<3, 3>(3, kAttitude) = -core::skew(lever_rate_n);
    out.R.bottomRightCorner<3, 3>() = obs.cov_velocity_ned_m2ps2;
  }
}

}  // namespace coopnav::estimator
