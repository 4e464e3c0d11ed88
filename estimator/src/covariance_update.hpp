// The EKF measurement update on H's non-zero columns (eq. 2: dy = H dx + w). Every measurement
// model touches only a few error states (the cooperative rows only rho, a pseudorange row only
// position, the lever arm's rho and the clock), so with c the k non-zero columns of H and m rows:
//   P_c = P(:, c) (17 x k),  P_cc = P(c, c),  H_c = H(:, c),  S = H_c P_cc H_c^T + R.
// The Joseph form (I - K H) P (I - K H)^T + K R K^T with the optimal gain K = P H^T S^-1 equals
// P - P_c H_c^T S^-1 H_c P_c^T, a positive semi-definite subtraction of rank min(m, k), formed
// in one of two algebraically equal ways:
//   m <= k (cooperative, magnetometer, ZUPT, PV): S = L L^T, W = P_c H_c^T L^-T (17 x m),
//     dx = W L^-1 y, NIS = |L^-1 y|^2, P -= W W^T (exactly symmetric: element (r, c) and (c, r)
//     subtract the same products in the same order).
//   m > k (pseudoranges: 20 rows on 4-11 columns): information form on the k columns, with the
//     rows whitened by R (R = I after it): J = H_c^T H_c, g = H_c^T y, P_cc = Lp Lp^T,
//     E = I + Lp^T J Lp (eigenvalues >= 1) = Le Le^T, U = P_c Lp^-T, N = I - E^-1,
//     dx = U E^-1 Lp^T g, P -= U N U^T. NIS = y^T S^-1 y = y^T (y - H dx) from the whitened
//     post-fit residuals (no difference of large quadratic forms), mirrored to exact symmetry.
//     O(m k^2 + 17^2 k) instead of O(m^2 (m + k)) for the m x m innovation covariance.
// prepare() computes everything before the covariance changes, so the caller can gate on the NIS
// and check that every variance stays positive before apply() touches P.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "coopnav/estimator/error_state.hpp"

namespace coopnav::estimator {

namespace update_detail {
using Small =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kErrorStateDim, kErrorStateDim>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kErrorStateDim, 1>;

// X <- X L^-T for lower-triangular n x n L, column by column (X L^T = B: column j of B is the
// sum over i <= j of L(j, i) X.col(i)).
template <class Lower, class Columns>
inline void right_solve_lower_transposed(const Lower& L, int n, Columns& X) {
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) X.col(j) -= L(j, i) * X.col(i);
    X.col(j) /= L(j, j);
  }
}

// Inverse of a symmetric positive definite n x n matrix from its lower Cholesky factor L:
// A^-1 = L^-T L^-1, with L^-1 by forward substitution.
inline void inverse_from_cholesky(const Small& L, Small& A_inv) {
  const int n = static_cast<int>(L.rows());
  Small L_inv = Small::Zero(n, n);
  for (int c = 0; c < n; ++c) {
    L_inv(c, c) = 1.0 / L(c, c);
    for (int r = c + 1; r < n; ++r) {
      double s = 0.0;
      for (int i = c; i < r; ++i) s += L(r, i) * L_inv(i, c);
      L_inv(r, c) = -s / L(r, r);
    }
  }
  A_inv.resize(n, n);
  A_inv.noalias() = L_inv.transpose().lazyProduct(L_inv);
}
}  // namespace update_detail

template <int R, int MaxR = R>
class ReducedUpdate {
 public:
  using Residual = Eigen::Matrix<double, R, 1, Eigen::ColMajor, MaxR, 1>;
  using Jacobian = Eigen::Matrix<double, R, kErrorStateDim, Eigen::RowMajor, MaxR, kErrorStateDim>;
  using Noise = Eigen::Matrix<double, R, R, Eigen::ColMajor, MaxR, MaxR>;

  // false: S (or R, or P_cc) is not positive definite, or the NIS or correction is not finite.
  bool prepare(const ErrorCovariance& P, const Residual& y, const Jacobian& H, const Noise& Rm) {
    m_ = static_cast<int>(y.rows());
    k_ = 0;
    for (int c = 0; c < kErrorStateDim; ++c)
      if ((H.col(c).array() != 0.0).any()) cols_[static_cast<std::size_t>(k_++)] = c;
    if (m_ == 0) return false;
    Hc_.resize(m_, k_);
    Pc_.resize(kErrorStateDim, k_);
    for (int j = 0; j < k_; ++j) {
      Hc_.col(j) = H.col(col(j));
      Pc_.col(j) = P.col(col(j));
    }
    const bool ok = m_ <= k_ ? prepare_few_rows(y, Rm) : prepare_many_rows(y, Rm);
    return ok && std::isfinite(nis_) && dx_.allFinite() && decrease_.allFinite();
  }

  double nis() const { return nis_; }
  const ErrorVector& dx() const { return dx_; }

  // Every updated variance P(i, i) - (subtracted diagonal) stays positive.
  bool keeps_variances_positive(const ErrorCovariance& P) const {
    return ((P.diagonal() - decrease_).array() > 0.0).all();
  }

  // P -= P_c H_c^T S^-1 H_c P_c^T (after prepare() on the same P).
  void apply(ErrorCovariance& P) const {
    if (k_ == 0) return;
    if (m_ <= k_) {
      // Element (r, c) subtracts W(r, i) W(c, i) for i = 0, 1, ... like element (c, r): P stays
      // exactly symmetric.
      for (int i = 0; i < m_; ++i)
        for (int c = 0; c < kErrorStateDim; ++c) P.col(c).noalias() -= W_(c, i) * W_.col(i);
      return;
    }
    P.noalias() -= V_.lazyProduct(U_.transpose());
    for (int c = 1; c < kErrorStateDim; ++c)
      for (int r = 0; r < c; ++r) P(r, c) = P(c, r);
  }

 private:
  using ColumnBlock = Eigen::Matrix<double, R, Eigen::Dynamic,
                                    (MaxR == 1 ? Eigen::RowMajor : Eigen::ColMajor), MaxR, kErrorStateDim>;
  using StateBlock =
      Eigen::Matrix<double, kErrorStateDim, Eigen::Dynamic, Eigen::ColMajor, kErrorStateDim, kErrorStateDim>;
  using RowFactor = Eigen::Matrix<double, kErrorStateDim, R, Eigen::ColMajor, kErrorStateDim, MaxR>;
  using Small = update_detail::Small;
  using SmallVector = update_detail::SmallVector;

  int col(int j) const { return cols_[static_cast<std::size_t>(j)]; }

  // k == 0 (H = 0) lands here too: S = R, no correction.
  bool prepare_few_rows(const Residual& y, const Noise& Rm) {
    Noise S = Rm;
    if (k_ > 0) {
      Small Pcc(k_, k_);
      for (int j = 0; j < k_; ++j)
        for (int i = 0; i < k_; ++i) Pcc(i, j) = Pc_(col(i), j);
      const ColumnBlock HP = Hc_.lazyProduct(Pcc);
      S.noalias() += HP.lazyProduct(Hc_.transpose());
    }
    const Eigen::LLT<Noise> llt(S);  // reads the lower triangle
    if (llt.info() != Eigen::Success) return false;
    Residual z = y;
    llt.matrixL().solveInPlace(z);
    nis_ = z.squaredNorm();
    if (k_ == 0) {
      dx_.setZero();
      decrease_.setZero();
      return true;
    }
    W_.resize(kErrorStateDim, m_);
    W_.noalias() = Pc_.lazyProduct(Hc_.transpose());                       // P H^T
    update_detail::right_solve_lower_transposed(llt.matrixLLT(), m_, W_);  // its lower triangle is L
    dx_.noalias() = W_.lazyProduct(z);
    decrease_ = W_.rowwise().squaredNorm();
    return true;
  }

  bool prepare_many_rows(const Residual& y, const Noise& Rm) {
    // Whiten the rows: diagonal R by 1 / sigma, a full R by its Cholesky factor.
    Residual yw = y;
    ColumnBlock Hw = Hc_;
    bool diagonal = true;
    for (int c = 0; c < m_ && diagonal; ++c)
      for (int r = 0; r < m_; ++r)
        if (r != c && Rm(r, c) != 0.0) {
          diagonal = false;
          break;
        }
    if (diagonal) {
      for (int r = 0; r < m_; ++r) {
        if (!(Rm(r, r) > 0.0)) return false;
        const double w = 1.0 / std::sqrt(Rm(r, r));
        yw(r) *= w;
        Hw.row(r) *= w;
      }
    } else {
      const Eigen::LLT<Noise> llt_r(Rm);
      if (llt_r.info() != Eigen::Success) return false;
      llt_r.matrixL().solveInPlace(yw);
      llt_r.matrixL().solveInPlace(Hw);
    }
    const Small J = Hw.transpose().lazyProduct(Hw);
    const SmallVector g = Hw.transpose().lazyProduct(yw);
    Small Pcc(k_, k_);
    for (int j = 0; j < k_; ++j)
      for (int i = 0; i < k_; ++i) Pcc(i, j) = Pc_(col(i), j);
    const Eigen::LLT<Small> llt_p(Pcc);
    if (llt_p.info() != Eigen::Success) return false;
    const Small Lp = llt_p.matrixL();
    Small E = Small::Identity(k_, k_);
    const Small J_Lp = J.lazyProduct(Lp);
    E.noalias() += Lp.transpose().lazyProduct(J_Lp);
    const Eigen::LLT<Small> llt_e(E);
    if (llt_e.info() != Eigen::Success) return false;
    Small E_inv;
    update_detail::inverse_from_cholesky(llt_e.matrixL(), E_inv);
    U_ = Pc_;
    update_detail::right_solve_lower_transposed(Lp, k_, U_);
    const SmallVector Lpt_g = Lp.transpose().lazyProduct(g);
    const SmallVector h = E_inv.lazyProduct(Lpt_g);
    dx_.noalias() = U_.lazyProduct(h);
    // N = I - E^-1 (symmetric, eigenvalues in [0, 1)).
    Small N = -0.5 * (E_inv + E_inv.transpose());
    N.diagonal().array() += 1.0;
    V_.resize(kErrorStateDim, k_);
    V_.noalias() = U_.lazyProduct(N);
    decrease_ = (V_.array() * U_.array()).rowwise().sum();
    // NIS = yw^T (yw - Hw dx_c).
    SmallVector dx_c(k_);
    for (int j = 0; j < k_; ++j) dx_c(j) = dx_(col(j));
    Residual post_fit = yw;
    post_fit.noalias() -= Hw.lazyProduct(dx_c);
    nis_ = yw.dot(post_fit);
    return true;
  }

  int m_ = 0, k_ = 0;
  std::array<int, kErrorStateDim> cols_{};
  ColumnBlock Hc_;
  StateBlock Pc_;
  double nis_ = 0.0;
  ErrorVector dx_ = ErrorVector::Zero();
  ErrorVector decrease_ = ErrorVector::Zero();  // the diagonal of the subtracted matrix
  RowFactor W_;                                 // few rows
  StateBlock U_, V_;                            // many rows: U = P_c Lp^-T, V = U N
};

}  // namespace coopnav::estimator
