#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "ideal_imu.hpp"
#include "simulated_flight.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;
constexpr std::int64_t kT0 = 1'400'000'000'000'000'000;
constexpr std::int64_t kImuStepNs = 5'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

NavState rest_state() {
  NavState x;
  x.t_gps_ns = kT0;
  x.lat_rad = 40.8 * kDeg_rad;
  x.lon_rad = 14.2 * kDeg_rad;
  x.height_m = 20.0;
  x.q_nb = q_nb_from_euler_321(90.0 * kDeg_rad, 0.0, 0.0);
  return x;
}

bool state_finite(const CooperativeFilter& f) { return is_finite(f.state()) && f.covariance().allFinite(); }

TEST(Filter, RejectsBadImuInputWithReasons) {
  CooperativeFilter f{FilterConfig{}};
  ImuSample s =
      test::ideal_imu(kT0 + kImuStepNs, rest_state(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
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
  const UpdateOutcome m = f.update_magnetometer_heading(kT0, 90.5 * kDeg_rad, 1.0 * kDeg_rad);
  EXPECT_TRUE(m.fused) << to_string(m.reason);
  EXPECT_GT(euler_321_rad(f.state().q_nb)(0), 90.0 * kDeg_rad);
  EXPECT_LT(f.covariance()(8, 8), P0(8, 8));
  // A heading 90 deg off fails the gate; NaN and non-positive sigma are refused.
  const ErrorCovariance P_before_gate = f.covariance();
  const NavState x_before_gate = f.state();
  EXPECT_EQ(f.update_magnetometer_heading(kT0, 180.0 * kDeg_rad, 0.5 * kDeg_rad).reason,
            Reason::gate_rejected);
  EXPECT_TRUE((f.covariance().array() == P_before_gate.array()).all());  // rejected: P and x untouched
  EXPECT_TRUE(f.state().q_nb.coeffs() == x_before_gate.q_nb.coeffs());
  EXPECT_EQ(f.update_magnetometer_heading(kT0, kNaN, 0.01).reason, Reason::non_finite_input);
  EXPECT_EQ(f.update_magnetometer_heading(kT0, 1.0, 0.0).reason, Reason::absurd_value);
  EXPECT_EQ(f.update_zero_velocity(kT0 + 1'000'000'000, 0.01).reason, Reason::ahead_of_state);
  // Slightly ahead of the latest IMU sample: propagated to the stamp with that sample held.
  ImuSample s =
      test::ideal_imu(kT0 + kImuStepNs, rest_state(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_TRUE(f.propagate(s).fused);
  EXPECT_TRUE(f.update_zero_velocity(kT0 + kImuStepNs + 8'000'000, 0.01).fused);
  EXPECT_EQ(f.state().t_gps_ns, kT0 + kImuStepNs + 8'000'000);
  s.t_gps_ns += kImuStepNs + 8'000'000;
  EXPECT_TRUE(f.propagate(s).fused);
  EXPECT_EQ(f.counters(Source::magnetometer).fused, 1u);
  EXPECT_EQ(f.counters(Source::magnetometer).rejected_total(), 3u);
  EXPECT_EQ(f.counters(Source::zero_velocity).rejected[static_cast<int>(Reason::ahead_of_state)], 1u);
  EXPECT_TRUE(state_finite(f));
}

}  // namespace
}  // namespace coopnav::estimator

namespace coopnav::estimator {
namespace {

struct RunStats {
  double mean_nees = 0.0;
  int nees_samples = 0;
  double coop_nis_per_row = 0.0;
  double pv_nis_per_row = 0.0;
};

// Seeded flight: 200 Hz IMU, 1 Hz GNSS position/velocity, 10 Hz magnetometer, 10 Hz cooperative.
RunStats run_flight(unsigned seed, double duration_s, bool cooperative) {
  test::SimulatedFlight sim(seed);
  sim.config.use_cooperative = cooperative;
  CooperativeFilter f(sim.config);
  EXPECT_TRUE(f.initialize(sim.initial_estimate, sim.sigmas));
  RunStats s;
  const int steps = static_cast<int>(duration_s / (test::SimulatedFlight::kImuStepNs * 1e-9));
  for (int k = 1; k <= steps; ++k) {
    EXPECT_TRUE(f.propagate(sim.step()).fused);
    if (k % 20 == 0) {
      f.update_magnetometer_heading(sim.truth.t_gps_ns, sim.magnetic_heading(), sim.sigma_mag_rad);
      f.update_cooperative(sim.cooperative(0));
      f.update_cooperative(sim.cooperative(1));
    }
    if (k % 200 == 0) {
      f.update_position_velocity(sim.position_velocity());
      if (k * 2 > steps) {  // second half: after convergence
        s.mean_nees += test::nees15(f, sim.truth);
        ++s.nees_samples;
      }
    }
  }
  s.mean_nees /= std::max(1, s.nees_samples);
  s.coop_nis_per_row = f.counters(Source::cooperative).mean_nis_per_row();
  s.pv_nis_per_row = f.counters(Source::position_velocity).mean_nis_per_row();
  return s;
}

// Monte Carlo consistency: the time- and run-averaged NEES of the 15 states divided by 15, and
// the NIS per row of each source, must be close to 1 (loose bounds: samples are correlated in time).
TEST(FilterConsistency, NeesAndNisWithinChiSquareBounds) {
  double nees = 0.0, coop = 0.0, pv = 0.0;
  constexpr int kRuns = 3;  // kept small: the suite also runs under ASan in a Debug build
  for (unsigned seed = 1; seed <= kRuns; ++seed) {
    const RunStats s = run_flight(seed, 40.0, true);
    nees += s.mean_nees / kRuns;
    coop += s.coop_nis_per_row / kRuns;
    pv += s.pv_nis_per_row / kRuns;
  }
  std::printf("ANEES/15 = %.3f, cooperative NIS/row = %.3f, GNSS PV NIS/row = %.3f\n", nees / 15.0, coop, pv);
  EXPECT_GT(nees / 15.0, 0.5);
  EXPECT_LT(nees / 15.0, 1.6);
  EXPECT_GT(coop, 0.85);
  EXPECT_LT(coop, 1.15);
  EXPECT_GT(pv, 0.7);
  EXPECT_LT(pv, 1.3);
}

// A cooperative measurement fed 0.2 s late lands on the same state as one fed on time.
TEST(Filter, DelayedMeasurementsEqualOnTimeOnes) {
  test::SimulatedFlight sim_a(42), sim_b(42);
  CooperativeFilter a(sim_a.config), b(sim_b.config);
  ASSERT_TRUE(a.initialize(sim_a.initial_estimate, sim_a.sigmas));
  ASSERT_TRUE(b.initialize(sim_b.initial_estimate, sim_b.sigmas));
  std::vector<CooperativeObs> pending;
  int delayed = 0;
  for (int k = 1; k <= 2000; ++k) {
    a.propagate(sim_a.step());
    b.propagate(sim_b.step());
    // Sequential EKF updates depend (to second order) on their order, so at epochs with both,
    // A fuses GNSS first, the order B ends up with when the cooperative one arrives late.
    if (k % 200 == 0) {
      a.update_position_velocity(sim_a.position_velocity());
      b.update_position_velocity(sim_b.position_velocity());
    }
    if (k % 20 == 0) {
      const CooperativeObs oa = sim_a.cooperative(0), ob = sim_b.cooperative(0);
      EXPECT_TRUE(a.update_cooperative(oa).fused);
      pending.push_back(ob);
    }
    // Deliver what is 0.2 s old, out of order in pairs.
    while (!pending.empty() && b.state().t_gps_ns - pending.front().t_gps_ns >= 200'000'000) {
      std::vector<CooperativeObs> batch(pending.begin(),
                                        pending.begin() + std::min<std::size_t>(2, pending.size()));
      if (batch.size() == 2 && b.state().t_gps_ns - batch[1].t_gps_ns < 200'000'000) batch.resize(1);
      pending.erase(pending.begin(), pending.begin() + static_cast<long>(batch.size()));
      for (auto it = batch.rbegin(); it != batch.rend(); ++it) {
        const UpdateOutcome o = b.update_cooperative(*it);
        EXPECT_TRUE(o.fused) << to_string(o.reason);
        EXPECT_TRUE(o.delayed);
        delayed += o.delayed ? 1 : 0;
      }
    }
  }
  // Flush the rest so both filters saw the same measurements.
  for (const CooperativeObs& o : pending) delayed += b.update_cooperative(o).delayed ? 1 : 0;
  EXPECT_GT(delayed, 80);
  const ErrorVector d = error_between(a.state(), b.state());
  EXPECT_LT(d.segment<3>(error_index::kAttitude).norm(), 1e-10);
  EXPECT_LT(d.segment<3>(error_index::kVelocity).norm(), 1e-9);
  EXPECT_LT(d.segment<3>(error_index::kAccelBias).norm(), 1e-10);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-9 * a.covariance().norm());
  EXPECT_EQ(b.counters(Source::cooperative).delayed, static_cast<std::uint64_t>(delayed));
  // Beyond the horizon: rejected as too old, the state untouched.
  CooperativeObs old = sim_b.cooperative(0);
  old.t_gps_ns -= 1'500'000'000;
  const NavState before = b.state();
  EXPECT_EQ(b.update_cooperative(old).reason, Reason::too_old);
  EXPECT_EQ(error_between(before, b.state()).norm(), 0.0);
}

TEST(Filter, CooperationSwitchesAndDeputyAllowList) {
  test::SimulatedFlight sim(3);
  sim.config.deputy_allow_list = {"deputy-2"};
  CooperativeFilter f(sim.config);
  ASSERT_TRUE(f.initialize(sim.initial_estimate, sim.sigmas));
  f.propagate(sim.step());
  EXPECT_EQ(f.update_cooperative(sim.cooperative(0)).reason, Reason::disabled);
  EXPECT_TRUE(f.update_cooperative(sim.cooperative(1)).fused);
  ASSERT_EQ(f.deputies_used_last_epoch().size(), 1u);
  EXPECT_EQ(f.deputies_used_last_epoch()[0], "deputy-2");
  ASSERT_EQ(f.deputies().size(), 1u);
  EXPECT_EQ(f.deputies()[0].fused, 1u);
  f.set_use_cooperative(false);
  EXPECT_EQ(f.update_cooperative(sim.cooperative(1)).reason, Reason::disabled);
  EXPECT_EQ(f.counters(Source::cooperative).rejected[static_cast<int>(Reason::disabled)], 2u);
}

// Cooperation is what makes the horizontal accelerometer biases observable (paper, Section 5.1):
// with the same seeded flight, their sigma ends much smaller with two deputies than without.
TEST(Filter, CooperationMakesHorizontalAccelBiasesObservable) {
  auto final_bias_sigma = [](bool coop) {
    test::SimulatedFlight sim(9);
    sim.config.use_cooperative = coop;
    CooperativeFilter f(sim.config);
    f.initialize(sim.initial_estimate, sim.sigmas);
    for (int k = 1; k <= 8000; ++k) {
      f.propagate(sim.step());
      if (k % 20 == 0) {
        f.update_magnetometer_heading(sim.truth.t_gps_ns, sim.magnetic_heading(), sim.sigma_mag_rad);
        f.update_cooperative(sim.cooperative(0));
        f.update_cooperative(sim.cooperative(1));
      }
      if (k % 200 == 0) f.update_position_velocity(sim.position_velocity());
    }
    const ErrorCovariance& P = f.covariance();
    return std::sqrt(P(error_index::kAccelBias, error_index::kAccelBias) +
                     P(error_index::kAccelBias + 1, error_index::kAccelBias + 1));
  };
  const double with = final_bias_sigma(true), without = final_bias_sigma(false);
  std::printf("horizontal accel bias sigma after 40 s: with cooperation %.2e, without %.2e m/s^2\n", with,
              without);
  EXPECT_LT(with, 0.3 * without);
}

TEST(Filter, AbsurdAndNonFiniteMeasurementsNeverReachTheState) {
  test::SimulatedFlight sim(5);
  CooperativeFilter f(sim.config);
  ASSERT_TRUE(f.initialize(sim.initial_estimate, sim.sigmas));
  for (int k = 0; k < 10; ++k) f.propagate(sim.step());
  CooperativeObs c = sim.cooperative(0);
  c.az_rad = kNaN;
  EXPECT_EQ(f.update_cooperative(c).reason, Reason::non_finite_input);
  c = sim.cooperative(0);
  c.el_rad = 3.0;
  EXPECT_EQ(f.update_cooperative(c).reason, Reason::absurd_value);
  c = sim.cooperative(0);
  c.cov_azel_rad2.setZero();
  EXPECT_EQ(f.update_cooperative(c).reason, Reason::absurd_value);
  c = sim.cooperative(0);
  c.r_sd_ned_m.setZero();
  EXPECT_EQ(f.update_cooperative(c).reason, Reason::bad_geometry);
  c = sim.cooperative(0);
  c.az_rad += 0.5;  // 30 deg off: the gate refuses it
  EXPECT_EQ(f.update_cooperative(c).reason, Reason::gate_rejected);
  PositionVelocityObs pv = sim.position_velocity();
  pv.height_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(f.update_position_velocity(pv).reason, Reason::non_finite_input);
  pv = sim.position_velocity();
  pv.lat_rad += 1e-3;  // 6 km jump
  EXPECT_EQ(f.update_position_velocity(pv).reason, Reason::gate_rejected);
  std::vector<PseudorangeObs> prs(3);
  prs[0].pseudorange_m = kNaN;
  const UpdateOutcome pr = f.update_pseudoranges(sim.truth.t_gps_ns, prs);
  EXPECT_FALSE(pr.fused);
  EXPECT_EQ(pr.rows_excluded, 3);
  EXPECT_EQ(f.update_zero_velocity(sim.truth.t_gps_ns, kNaN).reason, Reason::non_finite_input);
  EXPECT_TRUE(is_finite(f.state()));
  EXPECT_TRUE(f.covariance().allFinite());
  EXPECT_TRUE(f.update_cooperative(sim.cooperative(0)).fused);
}

}  // namespace
}  // namespace coopnav::estimator
