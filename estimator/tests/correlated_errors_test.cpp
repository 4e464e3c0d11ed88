// FilterConfig::inflate_correlated_cooperative_errors: the Gauss-Markov part of the cooperative
// covariance weighed by its effective number of independent samples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/cooperative_model.hpp"
#include "coopnav/estimator/filter_config.hpp"

namespace coopnav::estimator {
namespace {

TEST(CorrelatedErrors, VarianceFactorForKnownTauAndInterval) {
  const double a = std::exp(-0.1);
  EXPECT_NEAR(gauss_markov_variance_factor(10.0, 1.0), (1.0 + a) / (1.0 - a), 1e-12);
  EXPECT_NEAR(gauss_markov_variance_factor(10.0, 1.0), 20.0167, 1e-3);
  EXPECT_NEAR(gauss_markov_variance_factor(1000.0, 1.0) / 2000.0, 1.0, 1e-3);  // 2 tau / dt for tau >> dt
  EXPECT_LT(gauss_markov_variance_factor(0.1, 1.0), 1.0001);                   // tau << dt: white
  EXPECT_EQ(gauss_markov_variance_factor(0.0, 1.0), 1.0);
  EXPECT_EQ(gauss_markov_variance_factor(10.0, 0.0), 1.0);
}

// The factor is what it claims: the variance of the mean of N Gauss-Markov samples over sigma^2/N.
TEST(CorrelatedErrors, VarianceFactorMatchesMonteCarloMean) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double tau_s = 5.0, dt_s = 1.0, a = std::exp(-dt_s / tau_s);
  const int n = 2000, trials = 400;
  double sum_sq = 0.0;
  for (int t = 0; t < trials; ++t) {
    double g = unit(rng), sum = 0.0;
    for (int k = 0; k < n; ++k) {
      sum += g;
      g = a * g + std::sqrt(1.0 - a * a) * unit(rng);
    }
    sum_sq += (sum / n) * (sum / n);
  }
  const double ratio = (sum_sq / trials) / (1.0 / n);
  EXPECT_NEAR(ratio / gauss_markov_variance_factor(tau_s, dt_s), 1.0, 0.2);
}

// A constant observed through white + Gauss-Markov errors: weighing the total as white makes the
// estimate overconfident (NEES >> 1, the state dimension); inflating the correlated part brings
// NEES back to about 1.
double mean_nees(bool inflate) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double sigma_w = 0.02, sigma_g = 0.10, tau_s = 10.0, dt_s = 1.0, a = std::exp(-dt_s / tau_s);
  const double R =
      sigma_w * sigma_w + sigma_g * sigma_g * (inflate ? gauss_markov_variance_factor(tau_s, dt_s) : 1.0);
  double sum = 0.0;
  const int trials = 500;
  for (int t = 0; t < trials; ++t) {
    const double x_true = unit(rng);
    double x = 0.0, P = 1.0, g = sigma_g * unit(rng);
    for (int k = 0; k < 300; ++k) {
      const double z = x_true + g + sigma_w * unit(rng);
      const double K = P / (P + R);
      x += K * (z - x);
      P *= 1.0 - K;
      g = a * g + std::sqrt(1.0 - a * a) * sigma_g * unit(rng);
    }
    sum += (x - x_true) * (x - x_true) / P;
  }
  return sum / trials;
}

TEST(CorrelatedErrors, InflationMakesNeesConsistent) {
  const double white = mean_nees(false), inflated = mean_nees(true);
  EXPECT_GT(white, 8.0);
  EXPECT_GT(inflated, 0.6);
  EXPECT_LT(inflated, 1.6);
}

// In linearize_cooperative: off (default) ignores the correlated parts; on adds
// (f - 1) J Sigma_corr J^T + (f - 1) Sigma_cam,corr to R of eq. (11).
TEST(CorrelatedErrors, CooperativeRInflatesOnlyTheCorrelatedPart) {
  NavState x;
  x.lat_rad = 0.7;
  CooperativeObs o;
  const double r = 40.0;
  o.r_sd_ned_m = Eigen::Vector3d(r, 0.0, 0.0);  // forward camera, level chief heading north
  o.cov_r_sd_ned_m2 = Eigen::Vector3d(0.01, 0.0325 * 0.0325, 0.102 * 0.102).asDiagonal();
  o.cov_r_sd_correlated_ned_m2 = Eigen::Vector3d(0.0, 0.03 * 0.03, 0.10 * 0.10).asDiagonal();
  o.cdgnss_correlation_time_s = 10.0;
  const double s_cam = core::deg_to_rad(0.03);
  o.cov_azel_rad2 = Eigen::Matrix2d::Identity() * 2.0 * s_cam * s_cam;
  o.cov_azel_correlated_rad2 = Eigen::Matrix2d::Identity() * s_cam * s_cam;
  o.camera_correlation_time_s = 5.0;
  FilterConfig cfg;
  CooperativeObs white = o;
  white.cov_r_sd_correlated_ned_m2.setZero();
  white.cov_azel_correlated_rad2.setZero();
  const Eigen::Matrix2d R_off = linearize_cooperative(x, o, cfg).m.R;
  EXPECT_LT((R_off - linearize_cooperative(x, white, cfg).m.R).norm(), 1e-18);

  cfg.inflate_correlated_cooperative_errors = true;
  cfg.cooperative_interval_s = 1.0;
  const Eigen::Matrix2d R_on = linearize_cooperative(x, o, cfg).m.R;
  // Here du/dr = diag(0, 1, 1) / r: az sees the east error, el the down error (ReproducesEquation11ByHand).
  const double f_gnss = gauss_markov_variance_factor(10.0, 1.0),
               f_cam = gauss_markov_variance_factor(5.0, 1.0);
  const double az_expected = (o.cov_r_sd_ned_m2(1, 1) + (f_gnss - 1.0) * 0.03 * 0.03) / (r * r) +
                             (2.0 + f_cam - 1.0) * s_cam * s_cam;
  const double el_expected = (o.cov_r_sd_ned_m2(2, 2) + (f_gnss - 1.0) * 0.10 * 0.10) / (r * r) +
                             (2.0 + f_cam - 1.0) * s_cam * s_cam;
  EXPECT_NEAR(R_on(0, 0), az_expected, 1e-9 * az_expected);
  EXPECT_NEAR(R_on(1, 1), el_expected, 1e-9 * el_expected);
  EXPECT_NEAR(R_on(0, 1), 0.0, 1e-15);
  // A white observation is unaffected by the option.
  EXPECT_LT(
      (linearize_cooperative(x, white, cfg).m.R - linearize_cooperative(x, white, FilterConfig{}).m.R).norm(),
      1e-18);
}

}  // namespace
}  // namespace coopnav::estimator
