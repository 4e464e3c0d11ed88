// Alignment from the vehicle's own sensors (alignment.hpp): the quasi-static check of an IMU
// window and its levelling sigma, and the magnetometer heading (field vectors or a compass's
// headings) against a known attitude.
#include "coopnav/estimator/alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;
constexpr double kG = kStandardGravity_mps2;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

double wrap(double a) { return core::wrap_pi(a); }

// Earth field at a mid latitude: 25000 nT horizontal at the declination, 40000 nT down.
Eigen::Vector3d field_ned_nt(double declination_rad) {
  return {25000.0 * std::cos(declination_rad), 25000.0 * std::sin(declination_rad), 40000.0};
}

Eigen::Vector3d body_of(const Eigen::Vector3d& v_ned, double heading_rad, double pitch_rad, double roll_rad) {
  return q_nb_from_euler_321(heading_rad, pitch_rad, roll_rad).conjugate() * v_ned;
}

// A static window: f = C_n^b (0, 0, -g) plus bias and white noise, rate = Earth-rate-free bias.
std::vector<ImuSample> static_window(double pitch_rad, double roll_rad, const Eigen::Vector3d& accel_bias,
                                     double noise_mps2, std::mt19937& rng, int n = 2000) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<ImuSample> out(static_cast<std::size_t>(n));
  const Eigen::Vector3d f = body_of(Eigen::Vector3d(0.0, 0.0, -kG), 0.3, pitch_rad, roll_rad);
  for (int i = 0; i < n; ++i) {
    out[i].t_gps_ns = 5'000'000LL * (i + 1);
    out[i].specific_force_b_mps2 = f + accel_bias + noise_mps2 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    out[i].angular_rate_b_radps = Eigen::Vector3d(1e-4, -2e-4, 5e-5);
  }
  return out;
}

TEST(StaticWindow, StaticSamplesLevelAndMotionIsRefusedWithAReason) {
  std::mt19937 rng(7);
  std::vector<ImuSample> w =
      static_window(3.0 * kDeg_rad, -5.0 * kDeg_rad, Eigen::Vector3d::Zero(), 0.01, rng);
  StaticWindow s = assess_static_window(w);
  ASSERT_TRUE(s.ok) << s.reason;
  const auto level = level_from_specific_force(s.mean_specific_force_b_mps2);
  ASSERT_TRUE(level);
  EXPECT_NEAR(level->pitch_rad, 3.0 * kDeg_rad, 1e-3 * kDeg_rad * 100);
  EXPECT_NEAR(level->roll_rad, -5.0 * kDeg_rad, 1e-3 * kDeg_rad * 100);
  EXPECT_EQ(s.samples, 2000);

  // Accelerating at 1 m/s^2 along the body x axis.
  std::vector<ImuSample> a = w;
  for (auto& x : a) x.specific_force_b_mps2 += Eigen::Vector3d(1.0, 0.0, 0.0) * 3.0;
  s = assess_static_window(a);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("far from g"), std::string_view::npos) << s.reason;
  // Manoeuvring: the lateral force swings by +-1 m/s^2 around a mean of 1 g.
  a = w;
  for (std::size_t i = 0; i < a.size(); ++i) a[i].specific_force_b_mps2.y() += (i / 100) % 2 ? 1.0 : -1.0;
  s = assess_static_window(a);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("spreads"), std::string_view::npos) << s.reason;
  // Turning at 5 deg/s.
  a = w;
  for (auto& x : a) x.angular_rate_b_radps.z() = 5.0 * kDeg_rad;
  s = assess_static_window(a);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.reason.find("turning"), std::string_view::npos) << s.reason;
  // Non-finite samples are left out and counted; all of them non-finite is refused.
  a = w;
  for (std::size_t i = 0; i < a.size(); i += 10) a[i].specific_force_b_mps2.x() = kNaN;
  a[5].angular_rate_b_radps.z() = std::numeric_limits<double>::infinity();
  s = assess_static_window(a);
  EXPECT_TRUE(s.ok) << s.reason;
  EXPECT_EQ(s.non_finite, 201);
  EXPECT_EQ(s.samples, 1799);
  for (auto& x : a) x.specific_force_b_mps2.z() = kNaN;
  s = assess_static_window(a);
  EXPECT_FALSE(s.ok);
  EXPECT_FALSE(s.reason.empty());
  EXPECT_FALSE(assess_static_window({}).ok);
}

// levelling_sigma_rad against a seeded Monte Carlo of accelerometer biases and noise: the RMS
// pitch and roll error is within 20 % of the stated sigma.
TEST(StaticWindow, LevellingSigmaMatchesTheBiasAndNoiseMonteCarlo) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const double bias_sigma = 0.049, noise = 0.0094;
  double sum_e2 = 0.0, sum_s2 = 0.0;
  const int runs = 400;
  for (int run = 0; run < runs; ++run) {
    const double pitch = 10.0 * kDeg_rad * g(rng), roll = 10.0 * kDeg_rad * g(rng);
    const Eigen::Vector3d bias = bias_sigma * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const std::vector<ImuSample> w = static_window(pitch, roll, bias, noise, rng, 400);
    const StaticWindow s = assess_static_window(w);
    ASSERT_TRUE(s.ok) << s.reason;
    const auto level = level_from_specific_force(s.mean_specific_force_b_mps2);
    ASSERT_TRUE(level);
    const double sigma = levelling_sigma_rad(s, bias_sigma, noise);
    sum_e2 += 0.5 * (std::pow(level->pitch_rad - pitch, 2) + std::pow(wrap(level->roll_rad - roll), 2));
    sum_s2 += sigma * sigma;
  }
  const double ratio = std::sqrt(sum_e2 / sum_s2);
  std::printf("levelling: RMS tilt error / stated sigma = %.3f over %d runs\n", ratio, runs);
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 1.2);
}

// A vehicle that tilts through 1 deg during the window levels to its mean attitude; the sigma
// says so (the tilt change, 1 deg / sqrt(12) RMS, beyond the bias's 0.03 deg).
TEST(StaticWindow, TiltDuringTheWindowWidensTheLevellingSigma) {
  std::vector<ImuSample> w(2000);
  for (int i = 0; i < 2000; ++i) {
    const double roll = (-0.5 + i / 1999.0) * kDeg_rad;
    w[i].t_gps_ns = 5'000'000LL * (i + 1);
    w[i].specific_force_b_mps2 = body_of(Eigen::Vector3d(0.0, 0.0, -kG), 0.0, 0.0, roll);
  }
  const StaticWindow s = assess_static_window(w);
  ASSERT_TRUE(s.ok) << s.reason;
  const double sigma = levelling_sigma_rad(s, 5e-3, 0.0);
  EXPECT_NEAR(sigma, 1.0 * kDeg_rad / std::sqrt(12.0), 0.02 * kDeg_rad);
  EXPECT_LT(std::abs(level_from_specific_force(s.mean_specific_force_b_mps2)->roll_rad), 1e-4 * kDeg_rad);
}

TEST(MagnetometerHeading, NoiseFreeFieldGivesTheTrueHeadingExactly) {
  for (double declination_deg : {-12.0, 0.0, 3.5}) {
    for (double heading_deg : {-179.0, -90.0, -20.0, 0.0, 45.0, 135.0, 179.9}) {
      const double pitch = 6.0 * kDeg_rad, roll = -9.0 * kDeg_rad, heading = heading_deg * kDeg_rad;
      const std::vector<Eigen::Vector3d> field(
          20, body_of(field_ned_nt(declination_deg * kDeg_rad), heading, pitch, roll));
      MagneticHeadingOptions o;
      o.declination_rad = declination_deg * kDeg_rad;
      o.bias_sigma_rad = 0.0;
      const MagneticHeading h = heading_from_magnetometer(field, 0.0, Levelling{pitch, roll}, o);
      ASSERT_TRUE(h.ok) << h.reason;
      EXPECT_LT(std::abs(wrap(h.heading_rad - heading)), 1e-9)
          << heading_deg << " deg, declination " << declination_deg;
      EXPECT_EQ(h.sigma_rad, 0.0);
      EXPECT_LT(h.spread_rad, 1e-6);  // the chord of 1 - R: rounding of sqrt(eps)
      // A compass module reports the magnetic heading: the same true heading.
      const std::vector<double> compass(20, wrap(heading - o.declination_rad));
      const MagneticHeading c = heading_from_compass(compass, 0.5 * kDeg_rad, o);
      ASSERT_TRUE(c.ok) << c.reason;
      EXPECT_LT(std::abs(wrap(c.heading_rad - heading)), 1e-9);
      EXPECT_NEAR(c.sigma_rad, 0.5 * kDeg_rad / std::sqrt(20.0), 1e-9);
    }
  }
}

// Field noise of 300 nT per axis, 50 samples, a tilt error of 0.3 deg and a compass bias:
// the stated sigma is the RMS error over a seeded Monte Carlo (within 20 %).
TEST(MagnetometerHeading, SigmaMatchesTheMonteCarlo) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  const double field_sigma = 300.0, tilt_sigma = 0.3 * kDeg_rad;
  double sum_e2 = 0.0, sum_s2 = 0.0, sum_ce2 = 0.0, sum_cs2 = 0.0;
  const int runs = 500;
  for (int run = 0; run < runs; ++run) {
    const double heading = u(rng), pitch = 5.0 * kDeg_rad * g(rng), roll = 5.0 * kDeg_rad * g(rng);
    std::vector<Eigen::Vector3d> field;
    for (int i = 0; i < 50; ++i)
      field.push_back(body_of(field_ned_nt(0.0), heading, pitch, roll) +
                      field_sigma * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    MagneticHeadingOptions o;
    o.bias_sigma_rad = 0.0;
    o.tilt_sigma_rad = tilt_sigma;
    const Levelling level{pitch + tilt_sigma * g(rng), roll + tilt_sigma * g(rng)};
    const MagneticHeading h = heading_from_magnetometer(field, field_sigma, level, o);
    ASSERT_TRUE(h.ok) << h.reason;
    sum_e2 += std::pow(wrap(h.heading_rad - heading), 2);
    sum_s2 += h.sigma_rad * h.sigma_rad;

    // Compass: 0.5 deg white noise and a 2 deg (1 sigma) bias of this run.
    o.bias_sigma_rad = 2.0 * kDeg_rad;
    const double bias = o.bias_sigma_rad * g(rng);
    std::vector<double> compass;
    for (int i = 0; i < 100; ++i) compass.push_back(wrap(heading + bias + 0.5 * kDeg_rad * g(rng)));
    const MagneticHeading c = heading_from_compass(compass, 0.5 * kDeg_rad, o);
    ASSERT_TRUE(c.ok) << c.reason;
    sum_ce2 += std::pow(wrap(c.heading_rad - heading), 2);
    sum_cs2 += c.sigma_rad * c.sigma_rad;
  }
  const double ratio = std::sqrt(sum_e2 / sum_s2), compass_ratio = std::sqrt(sum_ce2 / sum_cs2);
  std::printf("magnetometer heading: RMS error / stated sigma = %.3f (field), %.3f (compass) over %d runs\n",
              ratio, compass_ratio, runs);
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 1.2);
  EXPECT_GT(compass_ratio, 0.8);
  EXPECT_LT(compass_ratio, 1.2);
}

TEST(MagnetometerHeading, BadInputIsRefusedWithAReason) {
  const Levelling level{2.0 * kDeg_rad, 1.0 * kDeg_rad};
  std::vector<Eigen::Vector3d> field(10, body_of(field_ned_nt(0.0), 0.5, level.pitch_rad, level.roll_rad));
  ASSERT_TRUE(heading_from_magnetometer(field, 100.0, level).ok);
  auto refused = [](const MagneticHeading& h, std::string_view what) {
    EXPECT_FALSE(h.ok) << what;
    EXPECT_NE(h.reason.find(what), std::string_view::npos) << h.reason;
  };
  refused(heading_from_magnetometer({}, 100.0, level), "no magnetometer");
  std::vector<Eigen::Vector3d> bad = field;
  bad[3].y() = kNaN;
  refused(heading_from_magnetometer(bad, 100.0, level), "non-finite");
  refused(heading_from_magnetometer(field, kNaN, level), "non-finite");
  refused(heading_from_magnetometer(field, 100.0, Levelling{kNaN, 0.0}), "non-finite");
  // A vertical field (at a magnetic pole): no horizontal direction.
  const std::vector<Eigen::Vector3d> vertical(
      10, body_of(Eigen::Vector3d(0.0, 0.0, 50000.0), 0.5, level.pitch_rad, level.roll_rad));
  refused(heading_from_magnetometer(vertical, 100.0, level), "too weak");
  // Turning during the window: the headings spread over 90 deg.
  bad.clear();
  for (int i = 0; i < 10; ++i)
    bad.push_back(body_of(field_ned_nt(0.0), i * 10.0 * kDeg_rad, level.pitch_rad, level.roll_rad));
  refused(heading_from_magnetometer(bad, 100.0, level), "spread");

  std::vector<double> compass(10, 0.3);
  ASSERT_TRUE(heading_from_compass(compass, 1.0 * kDeg_rad).ok);
  refused(heading_from_compass({}, 1.0 * kDeg_rad), "no compass");
  refused(heading_from_compass(compass, 0.0), "non-positive");
  refused(heading_from_compass(compass, kNaN), "non-finite");
  compass[4] = std::numeric_limits<double>::infinity();
  refused(heading_from_compass(compass, 1.0 * kDeg_rad), "non-finite");
  for (int i = 0; i < 10; ++i) compass[i] = i * 36.0 * kDeg_rad;
  refused(heading_from_compass(compass, 1.0 * kDeg_rad), "spread");
  MagneticHeadingOptions o;
  o.bias_sigma_rad = -1.0;
  refused(heading_from_compass(std::vector<double>(3, 0.1), 1.0 * kDeg_rad, o), "options");
}

TEST(CourseHeading, SigmaMatchesTheMonteCarloAndSlowMotionIsRefused) {
  std::mt19937 rng(13);
  std::normal_distribution<double> unit(0.0, 1.0);
  const double heading_rad = 2.5, speed_mps = 1.2, sigma_v_mps = 0.08, misalignment_rad = 0.1;
  const Eigen::Vector3d v(speed_mps * std::cos(heading_rad), speed_mps * std::sin(heading_rad), 0.05);
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * sigma_v_mps * sigma_v_mps;
  double sum_sq = 0.0, sum_sigma = 0.0;
  constexpr int kRuns = 4000;
  for (int i = 0; i < kRuns; ++i) {
    // The body points off the course by the misalignment; the measured velocity is noisy.
    const double body_rad = heading_rad + misalignment_rad * unit(rng);
    const Eigen::Vector3d v_meas = v + Eigen::Vector3d(sigma_v_mps * unit(rng), sigma_v_mps * unit(rng), 0.0);
    const CourseHeading h = heading_from_course(v_meas, cov, 0.5, misalignment_rad);
    ASSERT_TRUE(h.ok) << h.reason;
    const double e = core::wrap_pi(h.heading_rad - body_rad);
    sum_sq += e * e;
    sum_sigma += h.sigma_rad;
  }
  const double ratio = std::sqrt(sum_sq / kRuns) / (sum_sigma / kRuns);
  std::printf("course heading: Monte Carlo RMS error over the stated sigma %.3f\n", ratio);
  EXPECT_NEAR(ratio, 1.0, 0.06);

  const CourseHeading slow = heading_from_course(Eigen::Vector3d(0.3, 0.1, 0.0), cov, 0.5, misalignment_rad);
  EXPECT_FALSE(slow.ok);
  EXPECT_FALSE(slow.reason.empty());
  EXPECT_NEAR(slow.speed_mps, std::hypot(0.3, 0.1), 1e-12);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(heading_from_course(Eigen::Vector3d(nan, 1.0, 0.0), cov, 0.5, 0.1).ok);
  EXPECT_FALSE(heading_from_course(v, cov, 0.5, -1.0).ok);
}

}  // namespace
}  // namespace coopnav::estimator
