// The covariance kernels against dense textbook products on seeded random problems:
// the block-structured Phi P Phi^T (error_dynamics_blocks.hpp) against (I + F dt) P (I + F dt)^T
// with the dense F, and both reduced-column update forms (covariance_update.hpp) against the
// Joseph form (I - K H) P (I - K H)^T + K R K^T with K = P H^T S^-1.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "coopnav/estimator/error_dynamics.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "covariance_update.hpp"
#include "error_dynamics_blocks.hpp"
#include "random_nav_state.hpp"

namespace coopnav::estimator {
namespace {

// A random SPD covariance with the filter's typical spread of scales (geodetic radians next to
// metres and biases), so relative comparisons are meaningful per element.
ErrorCovariance random_covariance(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  ErrorCovariance A;
  for (int c = 0; c < kErrorStateDim; ++c)
    for (int r = 0; r < kErrorStateDim; ++r) A(r, c) = n(rng);
  ErrorVector scale;
  scale << 1e-6, 1e-6, 2.0, 0.3, 0.3, 0.3, 1e-2, 1e-2, 3e-2, 1e-2, 1e-2, 1e-2, 1e-4, 1e-4, 1e-4, 5.0, 0.5;
  const ErrorCovariance P = scale.asDiagonal() *
                            (A * A.transpose() / kErrorStateDim + 0.1 * ErrorCovariance::Identity()) *
                            scale.asDiagonal();
  return 0.5 * (P + P.transpose());
}

// Max |A - B| relative to the geometric mean of the diagonals (the natural scale of element r, c).
double scaled_difference(const ErrorCovariance& A, const ErrorCovariance& B) {
  double worst = 0.0;
  for (int c = 0; c < kErrorStateDim; ++c)
    for (int r = 0; r < kErrorStateDim; ++r) {
      const double s = std::sqrt(std::abs(B(r, r) * B(c, c)));
      worst = std::max(worst, std::abs(A(r, c) - B(r, c)) / s);
    }
  return worst;
}

double asymmetry(const ErrorCovariance& P) { return (P - P.transpose()).cwiseAbs().maxCoeff(); }

TEST(CovarianceKernels, BlockPropagationMatchesDenseProduct) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FilterConfig config;
  for (int trial = 0; trial < 20; ++trial) {
    const NavState x = testing::random_nav_state(rng);
    const Eigen::Vector3d f_b(3.0 * u(rng), 3.0 * u(rng), -9.8 + u(rng));
    const double dt = 0.002 + 0.05 * std::abs(u(rng));
    const ErrorCovariance P = random_covariance(rng);
    const ErrorCovariance F = error_dynamics_jacobian(x, f_b, Eigen::Vector3d::Zero(), config);
    const ErrorCovariance Phi = ErrorCovariance::Identity() + F * dt;
    const ErrorCovariance Q = discrete_process_noise(x, config, dt);
    const ErrorCovariance dense = Phi * P * Phi.transpose() + Q;

    ErrorCovariance blocks;
    propagate_covariance(error_dynamics_blocks(x, f_b, config), dt, P, blocks);
    add_process_noise(process_noise_terms(x, config, dt), blocks);
    EXPECT_LT(scaled_difference(blocks, dense), 1e-12) << "trial " << trial;
    EXPECT_EQ(asymmetry(blocks), 0.0) << "trial " << trial;  // exactly symmetric by construction
  }
}

// Joseph form with the optimal gain, all dense.
ErrorCovariance joseph(const ErrorCovariance& P, const Eigen::MatrixXd& H, const Eigen::MatrixXd& R,
                       const Eigen::VectorXd& y, ErrorVector& dx, double& nis) {
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::MatrixXd S_inv = S.inverse();
  const Eigen::MatrixXd K = P * H.transpose() * S_inv;
  dx = K * y;
  nis = y.dot(S_inv * y);
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(kErrorStateDim, kErrorStateDim) - K * H;
  return IKH * P * IKH.transpose() + K * R * K.transpose();
}

Eigen::MatrixXd random_jacobian(std::mt19937& rng, int m, const std::vector<int>& cols) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, kErrorStateDim);
  for (int c : cols)
    for (int r = 0; r < m; ++r) H(r, c) = n(rng);
  return H;
}

// A full (correlated) SPD R, or a diagonal one.
Eigen::MatrixXd random_noise(std::mt19937& rng, int m, bool correlated) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  if (!correlated) return Eigen::VectorXd::NullaryExpr(m, [&] { return u(rng); }).asDiagonal();
  Eigen::MatrixXd A(m, m);
  for (int c = 0; c < m; ++c)
    for (int r = 0; r < m; ++r) A(r, c) = n(rng);
  Eigen::MatrixXd R = A * A.transpose() / m + 0.2 * Eigen::MatrixXd::Identity(m, m);
  return 0.5 * (R + R.transpose());
}

// The update's Jacobian columns are scaled like the covariance so that H P H^T is of order R.
Eigen::MatrixXd scale_to(const Eigen::MatrixXd& H, const ErrorCovariance& P) {
  return H * P.diagonal().cwiseSqrt().cwiseInverse().asDiagonal();
}

template <int MaxR>
void check_update(std::mt19937& rng, int m, const std::vector<int>& cols, bool correlated) {
  const ErrorCovariance P = random_covariance(rng);
  const Eigen::MatrixXd H = scale_to(random_jacobian(rng, m, cols), P);
  const Eigen::MatrixXd R = random_noise(rng, m, correlated);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::VectorXd y = Eigen::VectorXd::NullaryExpr(m, [&] { return n(rng); });
  ErrorVector dx_ref;
  double nis_ref = 0.0;
  const ErrorCovariance P_ref = joseph(P, H, R, y, dx_ref, nis_ref);

  using U = ReducedUpdate<Eigen::Dynamic, MaxR>;
  U u;
  const typename U::Residual yy = y;
  const typename U::Jacobian HH = H;
  const typename U::Noise RR = R;
  ASSERT_TRUE(u.prepare(P, yy, HH, RR));
  ASSERT_TRUE(u.keeps_variances_positive(P));
  EXPECT_NEAR(u.nis(), nis_ref, 1e-9 * (1.0 + nis_ref));
  for (int i = 0; i < kErrorStateDim; ++i)
    EXPECT_NEAR(u.dx()(i), dx_ref(i), 1e-9 * std::sqrt(P(i, i))) << "state " << i;
  ErrorCovariance P_new = P;
  u.apply(P_new);
  EXPECT_LT(scaled_difference(P_new, P_ref), 1e-9) << "m " << m << " k " << cols.size();
  EXPECT_EQ(asymmetry(P_new), 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<ErrorCovariance>(P_new).eigenvalues().minCoeff(), 0.0);
}

TEST(CovarianceKernels, FewRowUpdateMatchesJosephForm) {
  std::mt19937 rng(7);
  using namespace error_index;
  for (int trial = 0; trial < 10; ++trial) {
    // Cooperative rows: 2 rows on rho; magnetometer: 1 row on rho; PV: 6 rows on 12 columns.
    check_update<6>(rng, 2, {kAttitude, kAttitude + 1, kAttitude + 2}, false);
    check_update<6>(rng, 2, {kAttitude, kAttitude + 1, kAttitude + 2}, true);
    check_update<6>(rng, 1, {kAttitude + 2}, false);
    check_update<6>(rng, 6, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, true);
  }
}

TEST(CovarianceKernels, ManyRowInformationFormMatchesJosephForm) {
  std::mt19937 rng(11);
  using namespace error_index;
  const std::vector<int> pr_cols = {0, 1, 2, kClockBias};                           // 4 columns
  const std::vector<int> lever_cols = {0, 1, 2, 6, 7, 8, kClockBias, kClockDrift};  // 8 columns
  for (int trial = 0; trial < 10; ++trial) {
    check_update<20>(rng, 20, pr_cols, false);
    check_update<20>(rng, 20, pr_cols, true);  // correlated R: whitened by its Cholesky factor
    check_update<20>(rng, 12, lever_cols, true);
    check_update<20>(rng, 9, lever_cols, false);
  }
}

TEST(CovarianceKernels, NonPositiveDefiniteInputIsRefusedBeforeTouchingP) {
  std::mt19937 rng(3);
  using namespace error_index;
  const ErrorCovariance P = random_covariance(rng);
  {  // few rows, R negative definite enough that S is not positive definite
    ReducedUpdate<2> u;
    const Eigen::Matrix<double, 2, kErrorStateDim, Eigen::RowMajor> H =
        scale_to(random_jacobian(rng, 2, {kAttitude, kAttitude + 1, kAttitude + 2}), P);
    const Eigen::Matrix2d R = -1e3 * Eigen::Matrix2d::Identity();
    EXPECT_FALSE(u.prepare(P, Eigen::Vector2d(0.1, -0.2), H, R));
  }
  {  // many rows, correlated R that is singular
    ReducedUpdate<Eigen::Dynamic, 20> u;
    using U = ReducedUpdate<Eigen::Dynamic, 20>;
    const U::Jacobian H = scale_to(random_jacobian(rng, 10, {0, 1, 2, kClockBias}), P);
    U::Noise R = U::Noise::Ones(10, 10);  // rank 1
    EXPECT_FALSE(u.prepare(P, U::Residual::Ones(10), H, R));
  }
  {  // many rows, a non-positive-definite P on the touched columns
    ErrorCovariance P_bad = P;
    P_bad(0, 0) = -P_bad(0, 0);
    ReducedUpdate<Eigen::Dynamic, 20> u;
    using U = ReducedUpdate<Eigen::Dynamic, 20>;
    const U::Jacobian H = scale_to(random_jacobian(rng, 10, {0, 1, 2, kClockBias}), P);
    EXPECT_FALSE(u.prepare(P_bad, U::Residual::Ones(10), H, U::Noise::Identity(10, 10)));
  }
}

// An update prepared but not applied (what the filter does on a gate rejection or when a variance
// would turn non-positive) leaves P bit for bit as it was; the subtraction that a variance check
// refuses is flagged by keeps_variances_positive().
TEST(CovarianceKernels, PrepareNeverTouchesPAndVarianceCheckFlagsOverConfidentUpdate) {
  std::mt19937 rng(5);
  using namespace error_index;
  const ErrorCovariance P = random_covariance(rng);
  const ErrorCovariance P_before = P;
  ReducedUpdate<Eigen::Dynamic, 20> u;
  using U = ReducedUpdate<Eigen::Dynamic, 20>;
  const U::Jacobian H = scale_to(random_jacobian(rng, 20, {0, 1, 2, kClockBias}), P);
  ASSERT_TRUE(u.prepare(P, U::Residual::Constant(20, 1e6), H, U::Noise::Identity(20, 20)));
  EXPECT_GT(u.nis(), 1e10);  // would be gate-rejected
  EXPECT_TRUE((P.array() == P_before.array()).all());

  // R negative but S still positive definite: the update would grow past P (a negative variance).
  ReducedUpdate<1> v;
  Eigen::Matrix<double, 1, kErrorStateDim, Eigen::RowMajor> h =
      Eigen::Matrix<double, 1, kErrorStateDim>::Zero();
  h(kAttitude + 2) = 1.0 / std::sqrt(P(kAttitude + 2, kAttitude + 2));
  const Eigen::Matrix<double, 1, 1> r(-0.9);  // S = 1 - 0.9 > 0, gain > 1
  ASSERT_TRUE(v.prepare(P, Eigen::Matrix<double, 1, 1>(0.0), h, r));
  EXPECT_FALSE(v.keeps_variances_positive(P));
  EXPECT_TRUE((P.array() == P_before.array()).all());
}

}  // namespace
}  // namespace coopnav::estimator
