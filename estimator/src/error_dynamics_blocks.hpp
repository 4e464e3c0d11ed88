// The non-zero 3x3 blocks of the error dynamics F (error_dynamics.hpp), so the filter can
// propagate the covariance with block products instead of dense 17x17 ones.
#pragma once

#include <Eigen/Core>

#include "coopnav/estimator/error_dynamics.hpp"
#include "coopnav/estimator/error_state.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "local_earth.hpp"

namespace coopnav::estimator {

struct ErrorDynamicsBlocks {
  Eigen::Matrix3d pp, pv;                // position rows
  Eigen::Matrix3d vp, vv, vr, vba;       // velocity rows
  Eigen::Matrix3d rp, rv, rr, rbg;       // attitude rows
  double inv_tau_accel = 0.0, inv_tau_gyro = 0.0;
};

ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                                          const FilterConfig& config);
ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                                          const FilterConfig& config, const LocalEarth& earth_terms);
ProcessNoiseTerms process_noise_terms(const NavState& x, const FilterConfig& config, double dt_s,
                                      const LocalEarth& earth_terms);
void strapdown_step(NavState& x, const Eigen::Vector3d& specific_force_b_mps2, const Eigen::Vector3d& angular_rate_b_radps,
                    double dt_s, const LocalEarth& earth_terms);

namespace detail {
// out.col(i) = M.col(i) + dt sum_k F(i, k) M.col(k) for the rows i of one 3x3 block of F:
// linear combinations of contiguous columns (axpys of 17), skipping F's zero coefficients.
template <class Out, class In>
inline void add_block_times_columns(const Eigen::Matrix3d& B, double dt, int row0, int col0, const In& M, Out& out) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) {
      const double f = B(r, c);
      if (f != 0.0) out.col(row0 + r).noalias() += (f * dt) * M.col(col0 + c);
    }
}
}  // namespace detail

// out = M Phi^T with Phi = I + F dt, from F's non-zero blocks (out must not alias M). Column i
// of the result is a combination of M's columns, so every operation is a vectorized axpy.
inline void multiply_by_transition_transpose(const ErrorDynamicsBlocks& b, double dt, const ErrorCovariance& M,
                                             ErrorCovariance& out) {
  using namespace error_index;
  out = M;  // the identity part
  using detail::add_block_times_columns;
  add_block_times_columns(b.pp, dt, kPosition, kPosition, M, out);
  add_block_times_columns(b.pv, dt, kPosition, kVelocity, M, out);
  add_block_times_columns(b.vp, dt, kVelocity, kPosition, M, out);
  add_block_times_columns(b.vv, dt, kVelocity, kVelocity, M, out);
  add_block_times_columns(b.vr, dt, kVelocity, kAttitude, M, out);
  add_block_times_columns(b.vba, dt, kVelocity, kAccelBias, M, out);
  add_block_times_columns(b.rp, dt, kAttitude, kPosition, M, out);
  add_block_times_columns(b.rv, dt, kAttitude, kVelocity, M, out);
  add_block_times_columns(b.rr, dt, kAttitude, kAttitude, M, out);
  add_block_times_columns(b.rbg, dt, kAttitude, kGyroBias, M, out);
  out.template middleCols<3>(kAccelBias) *= 1.0 - dt * b.inv_tau_accel;
  out.template middleCols<3>(kGyroBias) *= 1.0 - dt * b.inv_tau_gyro;
  out.col(kClockBias).noalias() += dt * M.col(kClockDrift);
}

// P = Phi P Phi^T (Phi = I + F dt) as (P Phi^T)^T Phi^T: two passes of the column kernel with a
// transpose between them, then the two triangles averaged.
inline void propagate_covariance(const ErrorDynamicsBlocks& b, double dt, ErrorCovariance& P, ErrorCovariance& scratch) {
  multiply_by_transition_transpose(b, dt, P, scratch);  // P Phi^T
  P = scratch.transpose();                              // Phi P
  multiply_by_transition_transpose(b, dt, P, scratch);  // Phi P Phi^T
  P = 0.5 * (scratch + scratch.transpose());
}

}  // namespace coopnav::estimator
