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
  Eigen::Matrix3d pp, pv;           // position rows
  Eigen::Matrix3d vp, vv, vr, vba;  // velocity rows
  Eigen::Matrix3d rp, rv, rr, rbg;  // attitude rows
  double inv_tau_accel = 0.0, inv_tau_gyro = 0.0;
};

ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                                          const FilterConfig& config);
ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                                          const FilterConfig& config, const LocalEarth& earth_terms);
ProcessNoiseTerms process_noise_terms(const NavState& x, const FilterConfig& config, double dt_s,
                                      const LocalEarth& earth_terms);
void strapdown_step(NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                    const Eigen::Vector3d& angular_rate_b_radps, double dt_s, const LocalEarth& earth_terms);

// The navigation rows (position, velocity, attitude) of dt F as sparse lists: row i of Phi is
// e_i + sum_j coeff[i][j] e_{col[i][j]}^T.
struct TransitionRows {
  std::array<int, 9> count{};
  std::array<std::array<int, 15>, 9> col;  // only the first count[i] entries are set
  std::array<std::array<double, 15>, 9> coeff;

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

// P_out = Phi P Phi^T with Phi = I + F dt (P_out must not alias P), from F's block structure.
// With the state split into navigation n = (dp, dv, rho) (9), biases b (6) and clock c (2),
//   Phi = [[Phi_nn, Phi_nb, 0], [0, D, 0], [0, 0, C]],  D = diag(1 - dt / tau),  C = [[1, dt], [0, 1]],
// only the 9 navigation rows of Phi are not trivial. W = P Phi_n^T (17 x 9) is the transpose of
// the navigation rows of Phi P: its column i is P's column i plus the columns listed in row i of
// dt F (contiguous, 17 doubles, accumulated in registers, stored once); T = W^T. Then
//   nn block: T Phi_n^T, column i = T's column i plus the listed columns (9-long), lower
//             triangle kept and mirrored;
//   bn, cn blocks: D W_b, C W_c;  nb, nc blocks: the same products of T's columns, which gives
//             the same values bit for bit (so P stays exactly symmetric without a transpose);
//   bb, cb, cc blocks: D P_bb D, C P_cb D, C P_cc C^T with products ordered symmetrically.
inline void propagate_covariance(const ErrorDynamicsBlocks& b, double dt, const ErrorCovariance& P,
                                 ErrorCovariance& P_out) {
  using namespace error_index;
  static_assert(kErrorStateDim == 17 && kAccelBias == 9 && kGyroBias == 12 && kClockBias == 15);
  constexpr int kNav = 9;
  const TransitionRows rows(b, dt);
  using Head = Eigen::Matrix<double, 16, 1>;
  Eigen::Matrix<double, kErrorStateDim, kNav> W;
  for (int i = 0; i < kNav; ++i) {
    const double* src = P.data() + kErrorStateDim * i;
    Head acc = Eigen::Map<const Head>(src);
    double tail = src[16];
    const auto ii = static_cast<std::size_t>(i);
    for (int j = 0; j < rows.count[ii]; ++j) {
      const double f = rows.coeff[ii][static_cast<std::size_t>(j)];
      const double* s = P.data() + kErrorStateDim * rows.col[ii][static_cast<std::size_t>(j)];
      acc.noalias() += f * Eigen::Map<const Head>(s);
      tail += f * s[16];
    }
    W.col(i).head<16>() = acc;
    W(16, i) = tail;
  }
  const Eigen::Matrix<double, kNav, kErrorStateDim> T = W.transpose();  // Phi_n P
  const double da = 1.0 - dt * b.inv_tau_accel, dg = 1.0 - dt * b.inv_tau_gyro;
  const Eigen::Matrix<double, 6, 1> d = (Eigen::Matrix<double, 6, 1>() << da, da, da, dg, dg, dg).finished();
  // Navigation columns.
  for (int i = 0; i < kNav; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    Eigen::Matrix<double, kNav, 1> acc = T.col(i);
    for (int j = 0; j < rows.count[ii]; ++j)
      acc.noalias() +=
          rows.coeff[ii][static_cast<std::size_t>(j)] * T.col(rows.col[ii][static_cast<std::size_t>(j)]);
    P_out.col(i).head<kNav>() = acc;
    P_out.col(i).segment<6>(kAccelBias) = d.cwiseProduct(W.col(i).segment<6>(kAccelBias));
    P_out(kClockBias, i) = W(kClockBias, i) + dt * W(kClockDrift, i);
    P_out(kClockDrift, i) = W(kClockDrift, i);
  }
  for (int c = 1; c < kNav; ++c)
    for (int r = 0; r < c; ++r) P_out(r, c) = P_out(c, r);
  // Bias columns.
  for (int j = 0; j < 6; ++j) {
    const int c = kAccelBias + j;
    P_out.col(c).head<kNav>() = d(j) * T.col(c);
    P_out.col(c).segment<6>(kAccelBias) = (d * d(j)).cwiseProduct(P.col(c).segment<6>(kAccelBias));
    P_out(kClockBias, c) = d(j) * (P(kClockBias, c) + dt * P(kClockDrift, c));
    P_out(kClockDrift, c) = d(j) * P(kClockDrift, c);
  }
  // Clock columns.
  P_out.col(kClockBias).head<kNav>() = T.col(kClockBias) + dt * T.col(kClockDrift);
  P_out.col(kClockBias).segment<6>(kAccelBias) = d.cwiseProduct(
      P.col(kClockBias).segment<6>(kAccelBias) + dt * P.col(kClockDrift).segment<6>(kAccelBias));
  P_out(kClockBias, kClockBias) =
      P(kClockBias, kClockBias) + dt * (2.0 * P(kClockDrift, kClockBias) + dt * P(kClockDrift, kClockDrift));
  P_out(kClockDrift, kClockBias) = P(kClockDrift, kClockBias) + dt * P(kClockDrift, kClockDrift);
  P_out.col(kClockDrift).head<kNav>() = T.col(kClockDrift);
  P_out.col(kClockDrift).segment<6>(kAccelBias) = d.cwiseProduct(P.col(kClockDrift).segment<6>(kAccelBias));
  P_out(kClockBias, kClockDrift) = P_out(kClockDrift, kClockBias);
  P_out(kClockDrift, kClockDrift) = P(kClockDrift, kClockDrift);
}

}  // namespace coopnav::estimator
