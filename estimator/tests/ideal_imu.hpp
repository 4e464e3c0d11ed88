// Test helper: the error-free IMU outputs of a known trajectory (inverse of the mechanization's
// physics): f_b = C_n^b (dv/dt + (2 w_ie + w_en) x v - g), w_ib_b = C_n^b w_in + w_nb_b.
#pragma once

#include <Eigen/Geometry>

#include "coopnav/core/earth.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/estimator/imu_sample.hpp"
#include "coopnav/estimator/mechanization.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator::test {

inline ImuSample ideal_imu(std::int64_t t_ns, const NavState& truth, const Eigen::Vector3d& v_dot_ned,
                           const Eigen::Vector3d& w_nb_b) {
  const Eigen::Vector3d w_ie = core::earth::earth_rate_ned_radps(truth.lat_rad);
  const Eigen::Vector3d w_en = transport_rate_ned_radps(truth.lat_rad, truth.height_m, truth.v_ned_mps);
  const Eigen::Vector3d g = earth::gravity_ned_closed_form_mps2(truth.lat_rad, truth.height_m);
  const Eigen::Vector3d f_n = v_dot_ned + (2.0 * w_ie + w_en).cross(truth.v_ned_mps) - g;
  const Eigen::Quaterniond q_bn = truth.q_nb.conjugate();
  return ImuSample{t_ns, q_bn * f_n, q_bn * (w_ie + w_en) + w_nb_b};
}

}  // namespace coopnav::estimator::test
