#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "coopnav/estimator/cooperative_filter.hpp"
#include "ideal_imu.hpp"

namespace coopnav::estimator {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::int64_t kT0 = 1'400'000'000'000'000'000;
constexpr std::int64_t kImuStepNs = 5'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

NavState rest_state() {
  NavState x;
  x.t_gps_ns = kT0;
  x.lat_rad = 40.8 * kDeg;
  x.lon_rad = 14.2 * kDeg;
  x.height_m = 20.0;
  x.q_nb = q_nb_from_euler_321(90.0 * kDeg, 0.0, 0.0);
  return x;
}

bool state_finite(const CooperativeFilter& f) { return is_finite(f.state()) && f.covariance().allFinite(); }

TEST(Filter, RejectsBadImuInputWithReasons) {
  CooperativeFilter f{FilterConfig{}};
  ImuSample s = test::ideal_imu(kT0 + kImuStepNs, rest_state(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(f.propagate(s).reason, Reason::not_initialized);
  ASSERT_TRUE(f.initialize(rest_state(), InitialSigmas{}));
  EXPECT_TRUE(f.propagate(s).fused);
  EXPECT_EQ(f.propagate(s).reason, Reason::time_backwards);  // same stamp again
  ImuSample bad = s;
  bad.t_gps_ns += kImuStepNs;
  bad.specific_force_b_mps2.x() = kNaN;
  EXPECT_EQ(f.propagate(bad).reason, Reason::non_finite_input);
  bad.specific_force_b_mps2.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.propagate(bad).reason, Reason::non_finite_input);
  bad.specific_force_b_mps2 = Eigen::Vector3d(0.0, 0.0, 1e6);
  EXPECT_EQ(f.propagate(bad).reason, Reason::absurd_value);
  ImuSample gap = s;
  gap.t_gps_ns += 500'000'000;  // 0.5 s gap: propagated in sub-steps, flagged
  const UpdateOutcome g = f.propagate(gap);
  EXPECT_TRUE(g.fused);
  EXPECT_EQ(g.reason, Reason::imu_gap);
  ImuSample far = gap;
  far.t_gps_ns += 60'000'000'000;  // a minute: rejected
  EXPECT_EQ(f.propagate(far).reason, Reason::imu_gap);
  EXPECT_FALSE(f.propagate(far).fused);
  const SourceCounters& c = f.counters(Source::imu);
  EXPECT_EQ(c.rejected[static_cast<int>(Reason::not_initialized)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(Reason::non_finite_input)], 2u);
  EXPECT_EQ(c.rejected[static_cast<int>(Reason::time_backwards)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(Reason::absurd_value)], 1u);
  EXPECT_TRUE(state_finite(f));
  EXPECT_EQ(f.state().t_gps_ns, gap.t_gps_ns);
}

TEST(Filter, ZeroVelocityAndMagnetometerFuseAndShrinkCovariance) {
  CooperativeFilter f{FilterConfig{}};
  ASSERT_TRUE(f.initialize(rest_state(), InitialSigmas{}));
  const ErrorCovariance P0 = f.covariance();
  const UpdateOutcome z = f.update_zero_velocity(kT0, 0.01);
  EXPECT_TRUE(z.fused) << to_string(z.reason);
  EXPECT_EQ(z.rows, 3);
  EXPECT_LT(f.covariance()(error_index::kVelocity, error_index::kVelocity), P0(3, 3));
  const UpdateOutcome m = f.update_magnetometer_heading(kT0, 90.5 * kDeg, 1.0 * kDeg);
  EXPECT_TRUE(m.fused) << to_string(m.reason);
  EXPECT_GT(euler_321_rad(f.state().q_nb)(0), 90.0 * kDeg);
  EXPECT_LT(f.covariance()(8, 8), P0(8, 8));
  // A heading 90 deg off fails the gate; NaN and non-positive sigma are refused.
  EXPECT_EQ(f.update_magnetometer_heading(kT0, 180.0 * kDeg, 0.5 * kDeg).reason, Reason::gate_rejected);
  EXPECT_EQ(f.update_magnetometer_heading(kT0, kNaN, 0.01).reason, Reason::non_finite_input);
  EXPECT_EQ(f.update_magnetometer_heading(kT0, 1.0, 0.0).reason, Reason::absurd_value);
  EXPECT_EQ(f.update_zero_velocity(kT0 + 1'000'000'000, 0.01).reason, Reason::ahead_of_state);
  EXPECT_EQ(f.counters(Source::magnetometer).fused, 1u);
  EXPECT_EQ(f.counters(Source::magnetometer).rejected_total(), 3u);
  EXPECT_TRUE(state_finite(f));
}

}  // namespace
}  // namespace coopnav::estimator
