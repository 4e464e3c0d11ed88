// The non-zero 3x3 blocks of the error dynamics F (error_dynamics.hpp), so the filter can
// propagate the covariance with block products instead of dense 17x17 ones.
#pragma once

#include <Eigen/Core>

#include "coopnav/estimator/error_state.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

struct ErrorDynamicsBlocks {
  Eigen::Matrix3d pp, pv;                // position rows
  Eigen::Matrix3d vp, vv, vr, vba;       // velocity rows
  Eigen::Matrix3d rp, rv, rr, rbg;       // attitude rows
  double inv_tau_accel = 0.0, inv_tau_gyro = 0.0;
};

ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                                          const FilterConfig& config);

// out = F M for a 17 x 17 matrix M, using only F's non-zero blocks (out must not alias M).
template <class In, class Out>
void multiply_by_error_dynamics(const ErrorDynamicsBlocks& b, const In& M, Out& out) {
  using namespace error_index;
  const auto Mp = M.template middleRows<3>(kPosition);
  const auto Mv = M.template middleRows<3>(kVelocity);
  const auto Mr = M.template middleRows<3>(kAttitude);
  const auto Mba = M.template middleRows<3>(kAccelBias);
  const auto Mbg = M.template middleRows<3>(kGyroBias);
  out.template middleRows<3>(kPosition).noalias() = b.pp.lazyProduct(Mp);
  out.template middleRows<3>(kPosition).noalias() += b.pv.lazyProduct(Mv);
  out.template middleRows<3>(kVelocity).noalias() = b.vp.lazyProduct(Mp);
  out.template middleRows<3>(kVelocity).noalias() += b.vv.lazyProduct(Mv);
  out.template middleRows<3>(kVelocity).noalias() += b.vr.lazyProduct(Mr);
  out.template middleRows<3>(kVelocity).noalias() += b.vba.lazyProduct(Mba);
  out.template middleRows<3>(kAttitude).noalias() = b.rp.lazyProduct(Mp);
  out.template middleRows<3>(kAttitude).noalias() += b.rv.lazyProduct(Mv);
  out.template middleRows<3>(kAttitude).noalias() += b.rr.lazyProduct(Mr);
  out.template middleRows<3>(kAttitude).noalias() += b.rbg.lazyProduct(Mbg);
  out.template middleRows<3>(kAccelBias) = -b.inv_tau_accel * Mba;
  out.template middleRows<3>(kGyroBias) = -b.inv_tau_gyro * Mbg;
  out.row(kClockBias) = M.row(kClockDrift);
  out.row(kClockDrift).setZero();
}

}  // namespace coopnav::estimator
