// The live swarm and the batch runner run the same filter. GIVEN the paper's two-deputy case at
// measurement fidelity and one seed, WHEN it runs through the batch runner (coopnav sim) and
// through an in-process live swarm on the step clock, THEN the chief's cooperative nav/state
// sequences are bit-identical.
//
// The live side: the sensors service's node (the chief's IMU, compass and truth), the chief's
// measurement-level gnss/raw, each deputy's measurement-level cdgnss/baseline and vision/los
// (published the scenario's latency after the epoch) and the estimator service's node, each its
// own participant on the in-process bus, every one stepped at each IMU stamp (plus 0.5 ms) in
// that order. Both sides take chief_core_config; the batch side feeds the core directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/services/sensors/node.hpp"
#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/chief_estimator.hpp"
#include "coopnav/sim_live/sources.hpp"
#include "coopnav/testing/data.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/vision_los.pb.h"

namespace coopnav::sim_live {
namespace {

bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock) {
  return bus::inproc::options(vehicle, clock, 77);
}

// What both sides must agree on: everything of nav/state but the envelope's header fields that
// name the sender (source, sequence) and the counters that the node adds to each message.
std::string comparable(v1::NavState m) {
  const std::int64_t t_ns = m.header().t_gps_ns();
  m.clear_header();
  m.mutable_header()->set_t_gps_ns(t_ns);
  m.clear_sources();
  m.clear_imu_samples();
  m.clear_updates();
  m.clear_rejected_measurements();
  m.clear_delayed_measurements();
  return m.SerializeAsString();
}

TEST(LiveEqualsBatch, PaperTwoDeputyCaseGivesBitIdenticalNavStates) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  auto nav =
      std::make_shared<const gnss::NavigationData>(gnss::NavigationData::from_rinex(nav_path->string()));
  // GIVEN the paper's (mu 0, delta-chi 70 deg, r 100 m) case, whole, with the scenario's seed
  const sim::Scenario s =
      sim::load_scenario(std::string(COOPNAV_SCENARIO_DIR) + "/paper/mu0_dchi70_r100.yaml");
  const std::uint64_t seed = s.seed;
  ASSERT_EQ(s.deputies().size(), 2u);

  // WHEN the batch runner runs it
  sim::RunOptions opt;
  opt.fidelity = sim::Fidelity::measurement;
  opt.record_nav = true;
  const sim::RunResult batch = sim::run_once(s, *nav, seed, opt);
  ASSERT_GT(batch.coop_nav.size(), 100u);

  // AND the in-process live swarm runs it
  const sim::SensorStreams streams = sim::simulate_chief_sensors(s, *nav, seed);
  const std::int64_t t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  const std::string chief = s.chief().id;
  bus::StepClock clock{t0_ns - 1'000'000'000};
  bus::Bus sensors_bus(inproc(chief, clock)), gnss_bus(inproc(chief, clock)), coop_bus(inproc(chief, clock)),
      estimator_bus(inproc(chief, clock));
  sensors_service::SensorsCore sensors_core(sensor_streams(s, streams, t0_ns, chief, 10.0), {});
  sensors_service::SensorsNode sensors(sensors_bus, sensors_core);
  MeasurementLevelGnss gnss(gnss_bus, s, streams, t0_ns);
  MeasurementLevelCooperative::Options co;
  co.delay_ns = std::llround(s.cooperative.latency_s * 1e9);
  MeasurementLevelCooperative cooperative(coop_bus, streams, t0_ns, co);
  sim::ChiefEstimatorInputs in;
  in.nav = nav;
  in.true_clock_bias_m0 = streams.true_receiver_clock_bias_m0;
  in.seed = seed;
  estimator_service::EstimatorCore core(sim::chief_core_config(s, in));
  estimator_service::EstimatorNode estimator(estimator_bus, core);
  std::vector<v1::NavState> live;
  for (const sim::ImuMeasurement& m : streams.imu) {
    clock.set(gps_ns_at(t0_ns, m.t_s) + 500'000);
    const std::int64_t now = clock.now_gps_ns();
    sensors.poll(now);
    gnss.step(now);
    cooperative.step(now);
    const auto& out = estimator.poll(now);
    live.insert(live.end(), out.begin(), out.end());
  }

  // THEN every deputy's halves were published and fused, and the sequences are bit-identical
  EXPECT_EQ(cooperative.baselines(), static_cast<std::uint64_t>(2 * s.duration_s * s.cooperative.rate_hz));
  EXPECT_GT(core.filter().counters(estimator::Source::cooperative).fused, 100u);
  ASSERT_EQ(live.size(), batch.coop_nav.size());
  std::size_t differing = 0, first_differing = live.size();
  for (std::size_t i = 0; i < live.size(); ++i) {
    v1::NavState b;
    estimator_service::to_message(batch.coop_nav[i], b);
    if (comparable(live[i]) != comparable(b)) {
      if (differing++ == 0) first_differing = i;
    }
  }
  EXPECT_EQ(differing, 0u) << "first at output " << first_differing << " of " << live.size();
  if (first_differing < live.size()) {
    v1::NavState b;
    estimator_service::to_message(batch.coop_nav[first_differing], b);
    ADD_FAILURE() << "live:\n" << live[first_differing].DebugString() << "batch:\n" << b.DebugString();
  }
}

// GIVEN a scenario whose deputies join and leave, WHEN the measurement-level cooperative source
// publishes its halves over the run, THEN a receiver gets each deputy's baseline and line of sight
// at every epoch of its window and none outside it.
TEST(LiveSources, CooperativeHalvesHonourTheDeputyWindows) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const sim::Scenario s =
      sim::load_scenario(std::string(COOPNAV_SCENARIO_DIR) + "/formations/mu0_dchi70_r100_join_leave.yaml");
  std::map<std::string, const sim::VehicleSpec*> deputy;
  for (const auto* d : s.deputies()) deputy[d->id] = d;
  const sim::SensorStreams streams = sim::simulate_chief_sensors(s, nav, s.seed);
  const std::int64_t t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  bus::StepClock clock{t0_ns};
  bus::Bus source_bus(inproc(s.chief().id, clock)), ground_bus(inproc("ground", clock));
  bus::Subscription<v1::CdgnssBaseline> baselines(ground_bus, bus::topic::cdgnss_baseline);
  bus::Subscription<v1::VisionLos> lines(ground_bus, bus::topic::vision_los);
  MeasurementLevelCooperative cooperative(source_bus, streams, t0_ns, {});

  std::map<std::string, int> got_baselines, got_lines;
  auto check = [&](const std::string& id, std::int64_t t_ns) {
    const double t_s = static_cast<double>(t_ns - t0_ns) * 1e-9;
    const sim::VehicleSpec* d = deputy.at(id);
    EXPECT_TRUE(d->present_at(t_s)) << id << " at t = " << t_s;
  };
  auto drain = [&] {
    while (auto b = baselines.take()) {
      check(b->message.deputy(), b->message.header().t_gps_ns());
      ++got_baselines[b->message.deputy()];
    }
    while (auto l = lines.take()) {
      check(l->message.deputy(), l->message.header().t_gps_ns());
      ++got_lines[l->message.deputy()];
    }
  };
  for (double t = 0.0; t <= s.duration_s + 1.0; t += 0.5) {
    clock.set(gps_ns_at(t0_ns, t));
    cooperative.step(clock.now_gps_ns());
    drain();
  }
  std::map<std::string, int> expected;
  int total = 0;
  for (const auto* d : s.deputies()) {
    for (int k = 1; k <= static_cast<int>(s.duration_s * s.cooperative.rate_hz); ++k)
      expected[d->id] += d->present_at(k / s.cooperative.rate_hz) ? 1 : 0;
    total += expected[d->id];
  }
  EXPECT_EQ(total, 179 + 180 + 181);
  EXPECT_EQ(cooperative.baselines(), static_cast<std::uint64_t>(total));
  EXPECT_EQ(cooperative.lines_of_sight(), static_cast<std::uint64_t>(total));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    int got = 0;
    for (const auto& [id, n] : got_lines) got += n;
    if (got >= total) break;
    (void)lines.wait(std::chrono::milliseconds(100));
    drain();
  }
  drain();
  EXPECT_EQ(got_baselines, expected);
  EXPECT_EQ(got_lines, expected);
}

}  // namespace
}  // namespace coopnav::sim_live
