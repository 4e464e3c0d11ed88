// Heading from the deputies' camera LOS and CDGNSS baselines after levelling
// (heading_from_cooperative in alignment.hpp) on a simulated geometry with a known heading.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/alignment.hpp"
#include "coopnav/estimator/cooperative_model.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;

struct Geometry {
  double heading_rad, pitch_rad, roll_rad;
  Eigen::Matrix3d C_bc;
  Eigen::Vector3d r_sc_b_m;
};

Geometry test_geometry(double heading_rad) {
  Geometry g{heading_rad, 4.0 * kDeg_rad, -7.0 * kDeg_rad, Eigen::Matrix3d::Identity(),
             Eigen::Vector3d(0.6, 0.15, -0.25)};
  // Camera tilted 15 deg up and 10 deg right of the nose (body -> CRF).
  g.C_bc = (Eigen::AngleAxisd(-15.0 * kDeg_rad, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(10.0 * kDeg_rad, Eigen::Vector3d::UnitZ()))
               .toRotationMatrix()
               .transpose();
  return g;
}

// The camera LOS of a deputy at r_sd^n from the chief CoM, eq. (9) on C_bc (C_n^b r_sd^n - r_sc^b).
CooperativeHeadingObs observe(const Geometry& g, const Eigen::Vector3d& r_sd_ned_m) {
  const Eigen::Matrix3d C_nb = q_nb_from_euler_321(g.heading_rad, g.pitch_rad, g.roll_rad).toRotationMatrix();
  const Eigen::Vector3d u_c = g.C_bc * (C_nb.transpose() * r_sd_ned_m - g.r_sc_b_m);
  const Eigen::Vector2d azel = core::azimuth_elevation_rad(u_c);
  CooperativeHeadingObs o;
  o.az_rad = azel(0);
  o.el_rad = azel(1);
  o.r_sd_ned_m = r_sd_ned_m;
  return o;
}

std::vector<Eigen::Vector3d> deputies_ahead(const Geometry& g) {
  // Roughly ahead of the camera, 40-120 m, above and below the chief.
  std::vector<Eigen::Vector3d> body = {{100.0, 10.0, -30.0}, {60.0, -25.0, -15.0}, {40.0, 20.0, 5.0}};
  const Eigen::Matrix3d C_nb = q_nb_from_euler_321(g.heading_rad, g.pitch_rad, g.roll_rad).toRotationMatrix();
  for (auto& r : body) r = C_nb * r;
  return body;
}

double wrap(double a) { return core::wrap_pi(a); }

TEST(HeadingFit, NoiseFreeGeometryGivesTheHeadingExactly) {
  for (double heading_deg : {-179.0, -120.0, -30.0, 0.0, 45.0, 91.0, 179.5}) {
    const Geometry g = test_geometry(heading_deg * kDeg_rad);
    std::vector<CooperativeHeadingObs> obs;
    for (const auto& r : deputies_ahead(g)) obs.push_back(observe(g, r));
    const Levelling level{g.pitch_rad, g.roll_rad};
    // Every deputy alone and all of them together.
    for (std::size_t j = 0; j <= obs.size(); ++j) {
      const std::span<const CooperativeHeadingObs> s =
          j < obs.size() ? std::span<const CooperativeHeadingObs>(&obs[j], 1)
                         : std::span<const CooperativeHeadingObs>(obs);
      const HeadingFit fit = heading_from_cooperative(s, level, g.C_bc, g.r_sc_b_m);
      ASSERT_TRUE(fit.ok) << fit.reason;
      EXPECT_LT(std::abs(wrap(fit.heading_rad - g.heading_rad)), 1e-9) << heading_deg << " deg, set " << j;
      EXPECT_LT(fit.rms_misfit_rad, 1e-6);
      EXPECT_EQ(fit.deputies_used, static_cast<int>(s.size()));
    }
  }
}

// With sigma_los = 1 mrad and 2 cm baselines the fit's first-order sigma (sigma_rad) is its
// actual spread: over a seeded Monte Carlo the RMS error is within 25 % of the mean sigma and no
// run is beyond 4.5 sigma (about 1 in 150000 for a Gaussian).
TEST(HeadingFit, NoisyMeasurementsStayWithinTheStatedSigma) {
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  const double sigma_los = 1e-3, sigma_baseline = 0.02;
  double sum_e2 = 0.0, sum_sigma2 = 0.0;
  const int runs = 400;
  for (int run = 0; run < runs; ++run) {
    const Geometry g =
        test_geometry(std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng));
    std::vector<CooperativeHeadingObs> obs;
    for (const auto& r : deputies_ahead(g)) {
      const Eigen::Vector3d noisy_r = r + sigma_baseline * Eigen::Vector3d(n(rng), n(rng), n(rng));
      CooperativeHeadingObs o = observe(g, r);
      o.az_rad += sigma_los * n(rng);
      o.el_rad += sigma_los * n(rng);
      o.r_sd_ned_m = noisy_r;
      o.sigma_los_rad = sigma_los;
      o.sigma_baseline_m = sigma_baseline;
      obs.push_back(o);
    }
    const HeadingFit fit =
        heading_from_cooperative(obs, Levelling{g.pitch_rad, g.roll_rad}, g.C_bc, g.r_sc_b_m);
    ASSERT_TRUE(fit.ok) << fit.reason;
    const double e = wrap(fit.heading_rad - g.heading_rad);
    EXPECT_LT(std::abs(e), 4.5 * fit.sigma_rad) << "run " << run;
    EXPECT_LT(fit.sigma_rad, 2e-3);  // three deputies at 40-100 m: about 1 mrad or better
    sum_e2 += e * e;
    sum_sigma2 += fit.sigma_rad * fit.sigma_rad;
  }
  const double ratio = std::sqrt(sum_e2 / sum_sigma2);
  std::printf("heading fit: RMS error / predicted sigma = %.3f over %d runs\n", ratio, runs);
  EXPECT_GT(ratio, 0.75);
  EXPECT_LT(ratio, 1.25);
}

TEST(HeadingFit, NearVerticalAndBadInputAreRefusedWithAReason) {
  const Geometry g = test_geometry(30.0 * kDeg_rad);
  const Levelling level{g.pitch_rad, g.roll_rad};
  // A deputy 100 m straight above (1 m off the vertical): no heading information.
  const CooperativeHeadingObs above = observe(g, Eigen::Vector3d(1.0, 0.5, -100.0));
  HeadingFit fit = heading_from_cooperative(std::span(&above, 1), level, g.C_bc, g.r_sc_b_m);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.reason.find("vertical"), std::string_view::npos) << fit.reason;
  // With a usable deputy as well, the vertical one is left out and the heading still exact.
  std::vector<CooperativeHeadingObs> obs = {above, observe(g, deputies_ahead(g)[0])};
  fit = heading_from_cooperative(obs, level, g.C_bc, g.r_sc_b_m);
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_EQ(fit.deputies_used, 1);
  EXPECT_LT(std::abs(wrap(fit.heading_rad - g.heading_rad)), 1e-9);
  // Non-finite or empty input.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CooperativeHeadingObs bad = obs[1];
  bad.az_rad = nan;
  EXPECT_FALSE(heading_from_cooperative(std::span(&bad, 1), level, g.C_bc, g.r_sc_b_m).ok);
  bad = obs[1];
  bad.r_sd_ned_m.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(heading_from_cooperative(std::span(&bad, 1), level, g.C_bc, g.r_sc_b_m).ok);
  EXPECT_FALSE(heading_from_cooperative(obs, Levelling{nan, 0.0}, g.C_bc, g.r_sc_b_m).ok);
  EXPECT_FALSE(heading_from_cooperative({}, level, g.C_bc, g.r_sc_b_m).ok);
  // A zero baseline.
  bad = obs[1];
  bad.r_sd_ned_m.setZero();
  fit = heading_from_cooperative(std::span(&bad, 1), level, g.C_bc, g.r_sc_b_m);
  EXPECT_FALSE(fit.ok);
  EXPECT_FALSE(fit.reason.empty());
}

}  // namespace
}  // namespace coopnav::estimator
