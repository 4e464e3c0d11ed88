// The non-zero 3x3 blocks of the error dynamics F (error_dynamics.hpp), so the filter can
// propagate the covariance with block products instead of dense 17x17 ones.
#pragma once

#include <Eigen/Core>
#include <array>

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

// The navigation rows (position, velocity, attitude) of dt F as sparse lists: row i of Phi is
// e_i + sum_j coeff[i][j] e_{col[i][j]}^T.
struct TransitionRows {
  std::array<int, 9> count{};
  std::array<std::array<int, 15>, 9> col{};
  std::array<std::array<double, 15>, 9> coeff{};

  TransitionRows(const ErrorDynamicsBlocks& b, double dt) {
    using namespace error_index;
    add(b.pp, dt, kPosition, kPosition);
    add(b.pv, dt, kPosition, kVelocity);
    add(b.vp, dt, kVelocity, kPosition);
    add(b.vv, dt, kVelocity, kVelocity);
    add(b.vr, dt, kVelocity, kAttitude);
    add(b.vba, dt, kVelocity, kAccelBias);
    add(b.rp, dt, kAttitude, kPosition);
    add(b.rv, dt, kAttitude, kVelocity);
    add(b.rr, dt, kAttitude, kAttitude);
    add(b.rbg, dt, kAttitude, kGyroBias);
  }

 private:
  void add(const Eigen::Matrix3d& B, double dt, int row0, int col0) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (B(r, c) != 0.0) {
          const auto i = static_cast<std::size_t>(row0 + r);
          const auto n = static_cast<std::size_t>(count[i]++);
          col[i][n] = col0 + c;
          coeff[i][n] = B(r, c) * dt;
        }
  }
};

// out = M Phi^T with Phi = I + F dt (out must not alias M). Column i of the result is M's column
// i plus a combination of M's columns (contiguous, 17 doubles): each is accumulated in registers
// (8 packets and a scalar) and stored once.
inline void multiply_by_transition_transpose(const ErrorDynamicsBlocks& b, const TransitionRows& rows, double dt,
                                             const ErrorCovariance& M, ErrorCovariance& out) {
  using namespace error_index;
  static_assert(kErrorStateDim == 17);
  using Head = Eigen::Matrix<double, 16, 1>;
  for (int i = 0; i < 9; ++i) {
    const double* src = M.data() + kErrorStateDim * i;
    Head acc = Eigen::Map<const Head>(src);
    double tail = src[16];
    const auto ii = static_cast<std::size_t>(i);
    for (int j = 0; j < rows.count[ii]; ++j) {
      const double f = rows.coeff[ii][static_cast<std::size_t>(j)];
      const double* s = M.data() + kErrorStateDim * rows.col[ii][static_cast<std::size_t>(j)];
      acc.noalias() += f * Eigen::Map<const Head>(s);
      tail += f * s[16];
    }
    double* dst = out.data() + kErrorStateDim * i;
    Eigen::Map<Head> dst_head(dst);
    dst_head = acc;
    dst[16] = tail;
  }
  out.template middleCols<3>(kAccelBias) = (1.0 - dt * b.inv_tau_accel) * M.template middleCols<3>(kAccelBias);
  out.template middleCols<3>(kGyroBias) = (1.0 - dt * b.inv_tau_gyro) * M.template middleCols<3>(kGyroBias);
  out.col(kClockBias) = M.col(kClockBias) + dt * M.col(kClockDrift);
  out.col(kClockDrift) = M.col(kClockDrift);
}

// P = Phi P Phi^T (Phi = I + F dt) as (P Phi^T)^T Phi^T: two passes of the column kernel with a
// transpose between them, then the two triangles averaged.
inline void propagate_covariance(const ErrorDynamicsBlocks& b, double dt, ErrorCovariance& P, ErrorCovariance& scratch) {
  const TransitionRows rows(b, dt);
  multiply_by_transition_transpose(b, rows, dt, P, scratch);  // P Phi^T
  P = scratch.transpose();                                    // Phi P
  multiply_by_transition_transpose(b, rows, dt, P, scratch);  // Phi P Phi^T
  P = 0.5 * (scratch + scratch.transpose());
}

}  // namespace coopnav::estimator
