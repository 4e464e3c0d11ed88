// ANEES and NIS against their chi-square bands: a linear-Gaussian system whose Kalman filter is
// exactly consistent lands inside the bands; the same filter with every covariance scaled down
// (same gain, same estimates, P four times too small) falls outside them.
#include "coopnav/sim/consistency.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "coopnav/estimator/chi_square.hpp"

namespace coopnav::sim {
namespace {

TEST(ChiSquareBand, MatchesTablesAndStaysContinuousAtTheApproximation) {
  // 10 runs of 6 states: chi2(60) quantiles 40.482 and 83.298 (tables), divided by 10.
  const ChiSquareBand b = chi_square_band_95(60, 10.0);
  EXPECT_NEAR(b.lower, 4.0482, 1e-3);
  EXPECT_NEAR(b.upper, 8.3298, 1e-3);
  EXPECT_TRUE(b.contains(6.0));
  EXPECT_FALSE(b.contains(9.0));
  // Wilson-Hilferty above 1000 degrees of freedom: against the exact quantile at 1000.
  const double exact_hi = estimator::chi_square_quantile(0.975, 1000) / 1000.0;
  const ChiSquareBand wh = chi_square_band_95(1001, 1001.0);
  EXPECT_NEAR(wh.upper, exact_hi, 2e-4);
  const ChiSquareBand wide = chi_square_band_95(120000, 120000.0);  // NIS per row over many rows
  EXPECT_NEAR(wide.lower, 1.0 - 1.96 * std::sqrt(2.0 / 120000.0), 1e-4);
  EXPECT_NEAR(wide.upper, 1.0 + 1.96 * std::sqrt(2.0 / 120000.0), 1e-4);
  EXPECT_EQ(chi_square_band_95(0, 1.0).upper, 0.0);
}

TEST(Nees, IsTheMahalanobisSquare) {
  Eigen::Matrix2d P;
  P << 4.0, 0.0, 0.0, 0.25;
  EXPECT_DOUBLE_EQ(nees(Eigen::Vector2d(2.0, 0.5), P), 2.0);
  EXPECT_TRUE(std::isnan(nees(Eigen::Vector2d(1.0, 1.0), Eigen::Matrix2d::Zero())));
}

// A 6-state random walk seen through two time-varying measurements (2 and 4 rows), run by an
// exact Kalman filter whose every covariance (P0, Q, R) is multiplied by `scale`.
std::vector<ConsistencySample> linear_gaussian_run(std::uint64_t seed, double scale, int steps) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  const double p0 = 1.0, q = 1e-3, r_a = 0.05, r_b = 0.2;
  auto gauss6 = [&](double sigma) {
    Vec6 v;
    for (int i = 0; i < 6; ++i) v[i] = sigma * n01(rng);
    return v;
  };
  Vec6 x = gauss6(std::sqrt(p0)), xh = Vec6::Zero();
  Mat6 P = Mat6::Identity() * p0 * scale;
  std::vector<ConsistencySample> out;
  for (int k = 1; k <= steps; ++k) {
    x += gauss6(std::sqrt(q));
    P += Mat6::Identity() * q * scale;
    ConsistencySample c;
    c.t_s = k;
    auto update = [&](int rows, double r, double& nis_out, int& rows_out) {
      Eigen::MatrixXd H(rows, 6);
      for (int i = 0; i < rows; ++i)
        for (int j = 0; j < 6; ++j) H(i, j) = n01(rng);
      Eigen::VectorXd v(rows);
      for (int i = 0; i < rows; ++i) v[i] = std::sqrt(r) * n01(rng);
      const Eigen::VectorXd y = H * x + v - H * xh;
      const Eigen::MatrixXd S = H * P * H.transpose() + Eigen::MatrixXd::Identity(rows, rows) * r * scale;
      nis_out += nees(y, S);
      rows_out += rows;
      const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
      xh += K * y;
      const Eigen::MatrixXd IKH = Mat6::Identity() - K * H;
      P = IKH * P * IKH.transpose() + K * (Eigen::MatrixXd::Identity(rows, rows) * r * scale) * K.transpose();
    };
    update(2, r_a, c.nis_cooperative, c.rows_cooperative);
    if (k % 5 == 0) update(4, r_b, c.nis_gnss, c.rows_gnss);
    const Vec6 e = x - xh;
    c.nees_bias = nees(e, P);
    c.nees_attitude = nees(e.head<3>(), P.topLeftCorner<3, 3>());
    out.push_back(c);
  }
  return out;
}

ConsistencySummary monte_carlo(double scale, int runs, int steps) {
  std::vector<std::vector<ConsistencySample>> all;
  for (int i = 0; i < runs; ++i)
    all.push_back(linear_gaussian_run(100 + static_cast<std::uint64_t>(i), scale, steps));
  std::vector<const std::vector<ConsistencySample>*> ptrs;
  for (const auto& r : all) ptrs.push_back(&r);
  return summarize_consistency(ptrs, 20.0);
}

TEST(Consistency, ExactKalmanFilterIsInsideEveryBand) {
  const ConsistencySummary c = monte_carlo(1.0, 20, 300);
  EXPECT_EQ(c.bias.states, 6);
  EXPECT_EQ(c.attitude.states, 3);
  EXPECT_EQ(c.bias.runs, 20);
  ASSERT_EQ(c.bias.t_s.size(), 300u);
  EXPECT_TRUE(c.bias.band.contains(c.bias.final_anees)) << c.bias.final_anees;
  EXPECT_TRUE(c.attitude.band.contains(c.attitude.final_anees)) << c.attitude.final_anees;
  EXPECT_NEAR(c.bias.mean_anees, 6.0, 0.5);
  EXPECT_NEAR(c.attitude.mean_anees, 3.0, 0.3);
  // About 95 % of the samples inside (consecutive samples are correlated: a loose floor).
  EXPECT_GE(c.bias.fraction_inside, 0.85);
  EXPECT_GE(c.attitude.fraction_inside, 0.85);
  EXPECT_TRUE(c.cooperative.band.contains(c.cooperative.per_row)) << c.cooperative.per_row;
  EXPECT_TRUE(c.gnss.band.contains(c.gnss.per_row)) << c.gnss.per_row;
  EXPECT_EQ(c.cooperative.rows, 20u * 2u * 281u);  // samples from t = 20 s
  EXPECT_EQ(c.gnss.epochs, 57);
  EXPECT_GE(c.cooperative.fraction_inside, 0.85);
  EXPECT_GE(c.gnss.fraction_inside, 0.85);
  EXPECT_NE(describe(c).find("bias ANEES final"), std::string::npos);
}

TEST(Consistency, CovarianceScaledDownFailsEveryBand) {
  // Same gain and estimates as the exact filter, P and S four times too small.
  const ConsistencySummary c = monte_carlo(0.25, 20, 300), exact = monte_carlo(1.0, 20, 300);
  EXPECT_GT(c.bias.final_anees, c.bias.band.upper);
  EXPECT_GT(c.attitude.final_anees, c.attitude.band.upper);
  EXPECT_NEAR(c.bias.mean_anees, 4.0 * exact.bias.mean_anees, 1e-6 * exact.bias.mean_anees);
  EXPECT_NEAR(c.cooperative.per_row, 4.0 * exact.cooperative.per_row, 1e-6);
  EXPECT_LT(c.bias.fraction_inside, 0.05);
  EXPECT_LT(c.attitude.fraction_inside, 0.05);
  EXPECT_GT(c.cooperative.per_row, c.cooperative.band.upper);
  EXPECT_GT(c.gnss.per_row, c.gnss.band.upper);
  EXPECT_LT(c.cooperative.fraction_inside, 0.05);
}

}  // namespace
}  // namespace coopnav::sim
