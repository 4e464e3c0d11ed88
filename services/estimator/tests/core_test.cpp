// The estimator core on simulated time (GIVEN/WHEN/THEN): the start-up state machine, and what it
// does with stale, late, out-of-order, duplicated, non-finite and foreign inputs.
#include "coopnav/services/estimator/core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "coopnav/core/units.hpp"
#include "static_chief.hpp"

namespace coopnav::estimator_service {
namespace {

using core::kDeg_rad;
using testing::kImuDt_ns;
using testing::kStart_ns;

// Feeds the chief's IMU (and a compass and fix at 10 Hz) from t0 for `seconds`, stepping the core
// every 100 ms of sample time. Returns the nav outputs.
std::vector<NavOutput> run(EstimatorCore& core, const testing::StaticChief& chief, std::int64_t& t_ns,
                           double seconds, bool with_fix = true, bool with_mag = true) {
  std::vector<NavOutput> out;
  const std::int64_t end_ns = t_ns + static_cast<std::int64_t>(seconds * 1e9);
  for (; t_ns < end_ns; t_ns += kImuDt_ns) {
    core.add_imu("chief", chief.imu(t_ns));
    if ((t_ns - kStart_ns) % 100'000'000 == 0) {
      if (with_fix) core.add_fix("chief", chief.fix(t_ns));
      if (with_mag) core.add_mag("chief", chief.compass(t_ns));
      auto o = core.step(t_ns);
      out.insert(out.end(), o.begin(), o.end());
    }
  }
  auto o = core.step(t_ns);  // the samples since the last step
  out.insert(out.end(), o.begin(), o.end());
  return out;
}

bool has_event(const std::vector<std::string>& events, const std::string& text) {
  return std::any_of(events.begin(), events.end(),
                     [&](const auto& e) { return e.find(text) != std::string::npos; });
}

TEST(EstimatorCore, WaitsForImuThenLevelsThenNavigatesFromItsOwnSensors) {
  // GIVEN a chief aligning from its sensors
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  // THEN before any input it waits for the IMU, and says nothing is published
  EXPECT_TRUE(core.step(kStart_ns).empty());
  EXPECT_EQ(core.phase(), Phase::waiting_for_imu);
  // WHEN one second of a still IMU has come (the window is 2 s)
  std::int64_t t = kStart_ns;
  run(core, chief, t, 1.0);
  // THEN it is levelling, collecting
  EXPECT_EQ(core.phase(), Phase::levelling);
  EXPECT_NE(core.waiting_for().find("collecting imu"), std::string::npos) << core.waiting_for();
  // WHEN the window is full, with a fix and a compass
  const auto out = run(core, chief, t, 2.0);
  // THEN it aligns from the magnetometer and navigates, heading within the compass's sigma
  EXPECT_EQ(core.phase(), Phase::navigating);
  const auto events = core.take_events();
  EXPECT_TRUE(has_event(events, "phase waiting_for_imu -> levelling"));
  EXPECT_TRUE(has_event(events, "phase levelling -> navigating"));
  EXPECT_TRUE(has_event(events, "alignment heading 30.0"));
  EXPECT_TRUE(has_event(events, "from magnetometer"));
  ASSERT_FALSE(out.empty());
  EXPECT_FALSE(out.back().aligning);
  const double heading = estimator::euler_321_rad(out.back().x.q_nb).x();
  EXPECT_NEAR(heading, chief.heading_rad, 3.0 * kDeg_rad);
  EXPECT_EQ(out.back().error_variances.size(), estimator::kErrorStateDim);
}

TEST(EstimatorCore, WithoutFixItKeepsLevellingAndSaysWhy) {
  // GIVEN a chief whose receiver gives no fix
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  // WHEN its window is full
  run(core, chief, t, 4.0, /*with_fix=*/false);
  // THEN it levels for ever, waiting for the fix
  EXPECT_EQ(core.phase(), Phase::levelling);
  EXPECT_FALSE(core.aligned());
  EXPECT_NE(core.waiting_for().find("no gnss/fix"), std::string::npos) << core.waiting_for();
}

TEST(EstimatorCore, AlignmentTimesOutOnTheRunClock) {
  // GIVEN an alignment time-out of 3 s and no fix
  const testing::StaticChief chief;
  CoreConfig c = testing::sensor_config();
  c.align.timeout_s = 3.0;
  EstimatorCore core(c);
  std::int64_t t = kStart_ns;
  // WHEN 2 s pass: not yet; WHEN 5 s: timed out, once, with the reason
  run(core, chief, t, 2.0, false);
  EXPECT_FALSE(core.alignment_timed_out());
  run(core, chief, t, 3.0, false);
  EXPECT_TRUE(core.alignment_timed_out());
  EXPECT_TRUE(has_event(core.take_events(), "timed out after 3 s: no gnss/fix"));
}

TEST(EstimatorCore, GivenInitialStateNavigatesAtTheFirstImuSample) {
  // GIVEN a simulation's initial state
  const testing::StaticChief chief;
  CoreConfig c = testing::sensor_config();
  int calls = 0;
  c.initial_state = [&](std::int64_t t_ns) {
    ++calls;
    return std::optional{std::pair{chief.truth(t_ns), estimator::InitialSigmas{}}};
  };
  EstimatorCore core(c);
  // WHEN the first IMU samples arrive
  std::int64_t t = kStart_ns;
  const auto out = run(core, chief, t, 1.0, false, false);
  // THEN it navigates at once, from that state, publishing at 2 Hz
  EXPECT_EQ(core.phase(), Phase::navigating);
  EXPECT_EQ(calls, 1);
  EXPECT_GE(out.size(), 1u);
  EXPECT_TRUE(has_event(core.take_events(), "phase waiting_for_imu -> navigating"));
}

TEST(EstimatorCore, ImuGapStallsAndAlignsAgain) {
  // GIVEN a navigating chief
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 3.0);
  ASSERT_EQ(core.phase(), Phase::navigating);
  (void)core.take_events();
  // WHEN its IMU stops for longer than the filter can bridge, then comes back
  t += core.config().filter.max_imu_interval_ns + 1'000'000'000;
  core.add_imu("chief", chief.imu(t));
  t += kImuDt_ns;
  core.step(t);
  // THEN it stalls, and stays stalled (vehicle/status: degraded) while it levels again
  auto events = core.take_events();
  EXPECT_TRUE(has_event(events, "IMU gap of 6.0 s")) << events.front();
  EXPECT_TRUE(has_event(events, "phase navigating -> stalled"));
  EXPECT_EQ(core.phase(), Phase::stalled);
  EXPECT_EQ(core.realignments(), 1u);
  EXPECT_FALSE(core.aligned());
  // WHEN a full window with a fix follows THEN it navigates again
  run(core, chief, t, 3.0);
  EXPECT_EQ(core.phase(), Phase::navigating);
  EXPECT_TRUE(has_event(core.take_events(), "phase stalled -> navigating"));
}

TEST(EstimatorCore, OutOfOrderDuplicatedAndForeignImuSamplesAreCountedNotUsed) {
  // GIVEN a navigating chief
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 3.0);
  ASSERT_EQ(core.phase(), Phase::navigating);
  const std::uint64_t propagated = core.filter().counters(estimator::Source::imu).fused;
  const std::uint64_t stale = core.rejections().of("estimator.stale_imu");
  // WHEN a sample arrives twice, one from the past arrives late, and another vehicle's arrives
  core.add_imu("chief", chief.imu(t));
  core.add_imu("chief", chief.imu(t));
  core.add_imu("chief", chief.imu(t - 500'000'000));
  core.add_imu("deputy1", chief.imu(t + kImuDt_ns));
  core.step(t);
  // THEN one is propagated, two are stale and one is another vehicle's
  EXPECT_EQ(core.filter().counters(estimator::Source::imu).fused, propagated + 1);
  EXPECT_EQ(core.rejections().of("estimator.stale_imu"), stale + 2);
  EXPECT_EQ(core.rejections().of("estimator.wrong_vehicle"), 1u);
}

TEST(EstimatorCore, ClockJumpBackwardsIsRefusedUntilTimeCatchesUp) {
  // GIVEN a navigating chief
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 3.0);
  const std::int64_t before_ns = core.filter().state().t_gps_ns;
  const std::uint64_t stale = core.rejections().of("estimator.stale_imu");
  // WHEN the IMU's clock jumps 2 s back for a second
  std::int64_t back = t - 2'000'000'000;
  run(core, chief, back, 1.0);
  // THEN those 100 samples are refused as stale and the state's time never goes back
  EXPECT_EQ(core.rejections().of("estimator.stale_imu"), stale + 100);
  EXPECT_EQ(core.filter().state().t_gps_ns, before_ns);
  // WHEN the clock is right again THEN it navigates on
  run(core, chief, t, 1.0);
  EXPECT_GT(core.filter().state().t_gps_ns, before_ns);
  EXPECT_EQ(core.phase(), Phase::navigating);
}

TEST(EstimatorCore, NonFiniteSamplesAreLeftOutBeforeAndRejectedAfterTheAlignment) {
  // GIVEN a chief levelling
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 1.0);
  // WHEN a NaN IMU sample, an Inf fix and a NaN compass arrive while it levels
  auto bad = chief.imu(t);
  bad.specific_force_b_mps2.x() = std::numeric_limits<double>::quiet_NaN();
  core.add_imu("chief", bad);
  auto fix = chief.fix(t);
  fix.lat_rad = std::numeric_limits<double>::infinity();
  core.add_fix("chief", fix);
  auto mag = chief.compass(t);
  mag.heading_rad = std::numeric_limits<double>::quiet_NaN();
  core.add_mag("chief", mag);
  t += kImuDt_ns;
  // THEN they are counted as invalid and the alignment goes on without them
  run(core, chief, t, 2.5);
  EXPECT_EQ(core.rejections().of("estimator.invalid_sample"), 3u);
  EXPECT_EQ(core.phase(), Phase::navigating);
  // WHEN a NaN sample arrives while navigating THEN the filter refuses it and the state stays finite
  bad.t_gps_ns = t;
  core.add_imu("chief", bad);
  core.step(t);
  EXPECT_GE(core.filter()
                .counters(estimator::Source::imu)
                .rejected[static_cast<int>(estimator::Reason::non_finite_input)],
            1u);
  EXPECT_TRUE(core.filter().state().q_nb.coeffs().allFinite());
}

TEST(EstimatorCore, DeputyPairsAreFusedAndLoneHalvesExpire) {
  // GIVEN a navigating chief
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 3.0);
  ASSERT_EQ(core.phase(), Phase::navigating);
  // WHEN deputy1 sends matching baseline and LOS for 5 epochs, and deputy2 only baselines
  for (int i = 0; i < 5; ++i) {
    const std::int64_t te = t + i * 200'000'000;
    core.add_baseline("chief", chief.baseline(1, te));
    core.add_los("chief", chief.los(1, te, core.config().filter));
    core.add_baseline("chief", chief.baseline(2, te));
  }
  run(core, chief, t, 5.0);
  // THEN deputy1's epochs are fused, deputy2's halves are counted unpaired once the history passes
  EXPECT_EQ(core.filter().counters(estimator::Source::cooperative).fused, 5u);
  EXPECT_EQ(core.rejections().of("estimator.unpaired_cooperative"), 5u);
  ASSERT_EQ(core.filter().deputies().size(), 1u);
  EXPECT_EQ(core.filter().deputies()[0].deputy_id, "deputy1");
}

TEST(EstimatorCore, NonFiniteLosIsRejectedByTheFilterAndCounted) {
  // GIVEN a navigating chief
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 3.0);
  // WHEN deputy1's LOS has a NaN azimuth
  auto los = chief.los(1, t, core.config().filter);
  los.az_rad = std::numeric_limits<double>::quiet_NaN();
  core.add_baseline("chief", chief.baseline(1, t));
  core.add_los("chief", los);
  run(core, chief, t, 1.0);
  // THEN the filter refuses it as non-finite, and the state stays finite
  const auto& c = core.filter().counters(estimator::Source::cooperative);
  EXPECT_EQ(c.fused, 0u);
  EXPECT_EQ(c.rejected[static_cast<int>(estimator::Reason::non_finite_input)], 1u);
  EXPECT_TRUE(core.filter().state().q_nb.coeffs().allFinite());
}

TEST(EstimatorCore, FloodingDeputyIsBoundedByThePairingHorizon) {
  // GIVEN a navigating chief
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  std::int64_t t = kStart_ns;
  run(core, chief, t, 3.0);
  // WHEN a deputy floods 20000 LOS on distinct milliseconds without any baseline
  for (int i = 0; i < 20000; ++i)
    core.add_los("chief", chief.los(1, t - 1'000'000'000 + i * 100'000, core.config().filter));
  run(core, chief, t, 5.0);
  // THEN every epoch is counted unpaired once the history horizon passes, none reaches the filter
  // (the 20000 LOS fall on 2001 epoch milliseconds; a newer LOS of an epoch replaces the older)
  EXPECT_EQ(core.rejections().of("estimator.unpaired_cooperative"), 2001u);
  EXPECT_EQ(core.filter().counters(estimator::Source::cooperative).fused, 0u);
}

TEST(EstimatorCore, WithoutImuTheAlignmentTimesOutAndKeepsNoBacklog) {
  // GIVEN a chief whose IMU never speaks, with a 3 s time-out
  const testing::StaticChief chief;
  CoreConfig c = testing::sensor_config();
  c.align.timeout_s = 3.0;
  EstimatorCore core(c);
  // WHEN fixes, compass headings and a deputy's halves keep coming for 5 s of run clock
  for (std::int64_t t = kStart_ns; t < kStart_ns + 5'000'000'000; t += 100'000'000) {
    core.add_fix("chief", chief.fix(t));
    core.add_mag("chief", chief.compass(t));
    core.add_baseline("chief", chief.baseline(2, t));
    core.step(t);
  }
  // THEN it times out waiting for the IMU, and the halves older than the pairing horizon are gone
  EXPECT_TRUE(core.alignment_timed_out());
  EXPECT_EQ(core.phase(), Phase::waiting_for_imu);
  EXPECT_GE(core.rejections().of("estimator.unpaired_cooperative"), 15u);
}

TEST(EstimatorCore, InitialStateOlderThanTheSamplesStillEndsTheStep) {
  // GIVEN an initial-state callback that always returns a state 8 s old (beyond the IMU limit)
  const testing::StaticChief chief;
  CoreConfig c = testing::sensor_config();
  c.initial_state = [&](std::int64_t t_ns) {
    return std::optional{std::pair{chief.truth(t_ns - 8'000'000'000), estimator::InitialSigmas{}}};
  };
  EstimatorCore core(c);
  // WHEN samples arrive THEN each state is refused with its samples, nothing piles up, and no
  // step loops: the filter never starts from a state it could not propagate
  std::int64_t t = kStart_ns;
  run(core, chief, t, 1.0, false, false);
  EXPECT_EQ(core.rejections().of("estimator.initial_state_too_old"), 11u);  // one per step
  EXPECT_EQ(core.rejections().of("estimator.stale_imu"), 100u);
  EXPECT_EQ(core.phase(), Phase::waiting_for_imu);
}

TEST(EstimatorCore, CooperativeInputsForAnotherChiefAreRefused) {
  // GIVEN a chief; WHEN baselines and LOS computed by another chief ('chief2') arrive
  const testing::StaticChief chief;
  EstimatorCore core(testing::sensor_config());
  core.add_baseline("chief2", chief.baseline(1, kStart_ns));
  core.add_los("chief2", chief.los(1, kStart_ns, core.config().filter));
  // THEN both are refused as another vehicle's
  EXPECT_EQ(core.rejections().of("estimator.wrong_vehicle"), 2u);
}

}  // namespace
}  // namespace coopnav::estimator_service
