// The soak: two simulated hours of the chief's services with eight deputies joining and leaving at
// random (seeded), in one process on the in-process bus and the step clock (docs/soak.md).
//
// GIVEN the 8-deputy formation for 2 h (soak_8_deputies_2h.yaml): the chief's sensors node (IMU,
// compass, truth), its measurement-level gnss/raw, the CDGNSS side (cdgnss/baseline) and the
// vision side (vision/los) as measurement-level sources that publish a deputy's halves only while
// it is joined, the estimator node, and a ground participant that reads vehicle/status and
// sim/truth; each deputy, while joined, its own participant running its sensors node (sim/truth,
// vehicle/status). A deputy leaves either cleanly (its participant closes: writer_gone) or killed
// (inproc::kill: liveliness_lost).
// WHEN the run goes through its 7200 s,
// THEN resident memory grows by less than 1 MiB after the first 10 simulated minutes, every topic's
// samples balance (published = delivered + counted drops, summed over the participants' bus
// counters), the filter stays within bounds of the truth with a finite covariance, and the peers
// the bus reports and the deputies the filter uses follow the joined set, back to none at the end.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/error_state.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/services/sensors/node.hpp"
#include "coopnav/sim/chief_estimator.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/sim_live/sources.hpp"
#include "coopnav/testing/data.hpp"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"

namespace coopnav::sim_live {
namespace {

constexpr int kDomain = 78;
constexpr double kWarmup_s = 600.0;         // RSS is compared from here on
constexpr double kAllLeave_s = 7200 - 300;  // every deputy gone for the last 5 minutes
constexpr std::int64_t kMaxGrowth_bytes = 1 << 20;

long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

// One deputy's presence: alternating joined and gone intervals, seeded.
struct Interval {
  double from_s, to_s;
  bool killed;  // how it ends: inproc::kill, else a clean close
};

std::vector<Interval> schedule(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> joined_s(120.0, 1200.0), gone_s(30.0, 600.0);
  std::bernoulli_distribution killed(0.5), starts_joined(0.6);
  std::vector<Interval> out;
  double t = starts_joined(rng) ? 0.0 : gone_s(rng);
  while (t < kAllLeave_s - 60.0) {
    const double end = std::min(t + joined_s(rng), kAllLeave_s);
    out.push_back({t, end, killed(rng)});
    t = end + gone_s(rng);
  }
  return out;
}

bool present(const std::vector<Interval>& windows, double t_s) {
  return std::any_of(windows.begin(), windows.end(),
                     [&](const Interval& w) { return t_s >= w.from_s && t_s < w.to_s; });
}

// A deputy while joined: its own participant and sensors node (sim/truth from 1 s past the join).
struct Deputy {
  std::string id;
  std::vector<Interval> windows;
  sensors_service::Streams streams;
  std::unique_ptr<bus::Bus> bus;
  std::unique_ptr<sensors_service::SensorsCore> core;
  std::unique_ptr<sensors_service::SensorsNode> node;
  std::size_t next_window = 0;
  int joins = 0, kills = 0;
};

std::map<std::string, bus::TopicCounters> sum(std::map<std::string, bus::TopicCounters> into,
                                              const std::vector<bus::TopicCounters>& add) {
  for (const auto& c : add) {
    bus::TopicCounters& t = into[c.topic];
    t.topic = c.topic;
    t.published += c.published;
    t.publish_failed += c.publish_failed;
    t.accepted += c.accepted;
    t.unparsable += c.unparsable;
    t.wrong_type += c.wrong_type;
    t.unsupported_schema += c.unsupported_schema;
    t.inconsistent_envelope += c.inconsistent_envelope;
    t.from_future += c.from_future;
    t.too_old += c.too_old;
    t.oversized += c.oversized;
    t.queue_overflow += c.queue_overflow;
    t.peers_joined += c.peers_joined;
    t.peers_left += c.peers_left;
  }
  return into;
}

TEST(Soak, TwoSimulatedHoursOfEightDeputiesJoiningAndLeaving) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  auto nav =
      std::make_shared<const gnss::NavigationData>(gnss::NavigationData::from_rinex(nav_path->string()));
  // GIVEN the 2 h scenario, its chief's streams and a seeded join/leave schedule per deputy
  const sim::Scenario s = sim::load_scenario(std::string(COOPNAV_SOAK_SCENARIO));
  ASSERT_EQ(s.deputies().size(), 8u);
  ASSERT_GE(s.duration_s, 7200.0);
  const sim::SensorStreams streams = sim::simulate_chief_sensors(s, *nav, s.seed);
  const std::int64_t t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  const std::string chief = s.chief().id;
  std::mt19937_64 rng(17);
  std::vector<Deputy> deputies;
  for (const auto* d : s.deputies()) {
    Deputy k;
    k.id = d->id;
    k.windows = schedule(rng);
    k.streams = sensor_streams(s, streams, t0_ns, d->id, 1.0);
    deputies.push_back(std::move(k));
  }
  auto joined_at = [&](const std::string& id, double t_s) {
    for (const Deputy& k : deputies)
      if (k.id == id) return present(k.windows, t_s);
    return false;
  };

  bus::StepClock clock{t0_ns - 1'000'000'000};
  auto opts = [&](const std::string& vehicle) { return bus::inproc::options(vehicle, clock, kDomain); };
  bus::Bus sensors_bus(opts(chief)), gnss_bus(opts(chief)), cdgnss_bus(opts(chief)), vision_bus(opts(chief)),
      estimator_bus(opts(chief)), ground_bus(opts("ground"));
  // The ground's readers first, so that every sample written has its reader.
  bus::Subscription<v1::VehicleStatus> status_sub(ground_bus, bus::topic::vehicle_status);
  bus::Subscription<v1::SimTruth> truth_sub(ground_bus, bus::topic::sim_truth);
  bus::Subscription<v1::NavState> nav_sub(ground_bus, bus::topic::nav_state);
  sim::ChiefEstimatorInputs in;
  in.nav = nav;
  in.true_clock_bias_m0 = streams.true_receiver_clock_bias_m0;
  in.seed = s.seed;
  estimator_service::EstimatorCore core(sim::chief_core_config(s, in));
  estimator_service::EstimatorNode estimator(estimator_bus, core);
  sensors_service::SensorsCore sensors_core(sensor_streams(s, streams, t0_ns, chief, 1.0), {});
  sensors_service::SensorsNode sensors(sensors_bus, sensors_core);
  MeasurementLevelGnss gnss(gnss_bus, s, streams, t0_ns);
  MeasurementLevelCooperative::Options co;
  co.delay_ns = std::llround(s.cooperative.latency_s * 1e9);
  co.present = [&](const std::string& id, std::int64_t t_ns) {
    return joined_at(id, static_cast<double>(t_ns - t0_ns) * 1e-9);
  };
  co.lines_of_sight = false;
  MeasurementLevelCooperative cdgnss(cdgnss_bus, streams, t0_ns, co);
  co.baselines = false;
  co.lines_of_sight = true;
  MeasurementLevelCooperative vision(vision_bus, streams, t0_ns, co);

  std::map<std::string, bus::TopicCounters> closed;  // counters of the deputies' closed participants
  const double imu_dt_s = 1.0 / s.imu.rate_hz;
  // Divergence bounds: the yaw gyro bias is weakly observable while no deputy is joined, so its
  // bound is under half the 260 deg/h repeatability the filter starts from, not its stability.
  const Eigen::Vector3d kGyroBound_radps = Eigen::Vector3d::Constant(120.0 * core::kDeg_rad / 3600.0);
  const Eigen::Vector3d kAccelBound_mps2 = Eigen::Vector3d::Constant(2e-3 * 9.80665);
  const Eigen::Vector3d kAttBound_deg(5.0, 0.5, 0.5);  // heading, pitch, roll
  Eigen::Vector3d max_gyro = Eigen::Vector3d::Zero(), max_accel = Eigen::Vector3d::Zero(),
                  max_att = Eigen::Vector3d::Zero();
  double max_position_m = 0.0;
  std::size_t nav_states = 0, non_finite = 0, peer_checks = 0, peer_mismatches = 0, used_outside = 0,
              used_all = 0, max_filter_deputies = 0;
  long rss_warm = 0, rss_max_after = 0, rss_start = resident_bytes();
  std::vector<std::pair<int, long>> rss_by_minute;
  double last_change_s = 0.0;
  std::uint64_t status_seen = 0;

  // WHEN the run goes through its two hours, every participant stepped at each IMU stamp
  for (std::size_t i = 0; i < streams.imu.size(); ++i) {
    const double t_s = streams.imu[i].t_s;
    clock.set(gps_ns_at(t0_ns, t_s) + 500'000);
    const std::int64_t now = clock.now_gps_ns();
    // deputies join and leave at their window edges
    for (Deputy& k : deputies) {
      const bool in_window = present(k.windows, t_s);
      if (in_window && !k.bus) {
        k.bus = std::make_unique<bus::Bus>(opts(k.id));
        sensors_service::CoreConfig cc;
        k.core = std::make_unique<sensors_service::SensorsCore>(k.streams, cc);
        k.node = std::make_unique<sensors_service::SensorsNode>(*k.bus, *k.core);
        ++k.joins;
        last_change_s = t_s;
      } else if (!in_window && k.bus) {
        const auto w = std::find_if(k.windows.begin(), k.windows.end(),
                                    [&](const Interval& x) { return std::abs(x.to_s - t_s) < 1.0; });
        if (w != k.windows.end() && w->killed) {
          bus::inproc::kill(*k.bus);
          ++k.kills;
        }
        closed = sum(std::move(closed), k.bus->counters());
        k.node.reset();
        k.core.reset();
        k.bus.reset();
        last_change_s = t_s;
      }
      if (k.node && i % 10 == 0) k.node->poll(now);
    }
    sensors.poll(now);
    gnss.step(now);
    cdgnss.step(now);
    vision.step(now);
    for (const v1::NavState& m : estimator.poll(now)) {
      ++nav_states;
      const double tn_s = static_cast<double>(m.header().t_gps_ns() - t0_ns) * 1e-9;
      const sim::TruthState x = sim::truth_at(*s.chief().path, s.origin, tn_s);
      const auto& b =
          streams
              .imu[std::min(streams.imu.size() - 1, static_cast<std::size_t>(std::llround(tn_s / imu_dt_s)))];
      const Eigen::Vector3d gyro(m.gyro_bias_b_radps().x(), m.gyro_bias_b_radps().y(),
                                 m.gyro_bias_b_radps().z());
      const Eigen::Vector3d accel(m.accel_bias_b_mps2().x(), m.accel_bias_b_mps2().y(),
                                  m.accel_bias_b_mps2().z());
      const Eigen::Vector3d att(core::wrap_pi(m.attitude().heading_rad() - x.euler_321_rad.x()),
                                m.attitude().pitch_rad() - x.euler_321_rad.y(),
                                m.attitude().roll_rad() - x.euler_321_rad.z());
      const auto r = core::earth::radii_of_curvature(x.lat_rad);
      const Eigen::Vector3d dp((m.position().lat_rad() - x.lat_rad) * r.meridian_m,
                               (m.position().lon_rad() - x.lon_rad) * r.transverse_m * std::cos(x.lat_rad),
                               m.position().height_m() - x.height_m);
      if (tn_s > 60.0) {  // after the initial convergence
        max_gyro = max_gyro.cwiseMax((gyro - b.true_gyro_bias_b_radps).cwiseAbs());
        max_accel = max_accel.cwiseMax((accel - b.true_accel_bias_b_mps2).cwiseAbs());
        max_att = max_att.cwiseMax(att.cwiseAbs() / core::kDeg_rad);
        max_position_m = std::max(max_position_m, dp.norm());
      }
      bool finite = m.error_covariance().values_size() == static_cast<int>(estimator::kErrorStateDim);
      for (const double v : m.error_covariance().values()) finite = finite && std::isfinite(v) && v >= 0.0;
      if (!finite) ++non_finite;
      // the deputies the filter used were joined within its window; all of them when settled
      std::size_t joined_now = 0;
      for (const Deputy& k : deputies) joined_now += present(k.windows, tn_s) ? 1 : 0;
      for (const auto& d : m.deputies_used())
        if (!joined_at(d, tn_s) && !joined_at(d, tn_s - 3.0)) ++used_outside;
      if (static_cast<std::size_t>(m.deputies_used_size()) == joined_now) ++used_all;
      max_filter_deputies = std::max(max_filter_deputies, core.filter().deputies().size());
    }
    (void)core.take_events();
    if (i % static_cast<std::size_t>(s.imu.rate_hz) == 0) {  // each second: the ground reads
      bus::inproc::check_deadlines(kDomain);
      while (status_sub.take()) ++status_seen;
      while (truth_sub.take()) {
      }
      while (nav_sub.take()) {
      }
      (void)status_sub.take_peer_events();
      (void)truth_sub.take_peer_events();
      if (t_s - last_change_s > 3.0) {  // the bus's peers: the chief and the joined deputies
        std::set<std::string> expected{chief};
        for (const Deputy& k : deputies)
          if (k.bus) expected.insert(k.id);
        const auto peers = truth_sub.peers();
        ++peer_checks;
        if (std::set<std::string>(peers.begin(), peers.end()) != expected) ++peer_mismatches;
      }
    }
    if (i % static_cast<std::size_t>(60 * s.imu.rate_hz) == 0) {
      const long rss = resident_bytes();
      rss_by_minute.emplace_back(static_cast<int>(t_s / 60.0), rss);
      if (t_s >= kWarmup_s && rss_warm == 0) rss_warm = rss;
      if (rss_warm > 0) rss_max_after = std::max(rss_max_after, rss);
    }
  }
  const long rss_end = resident_bytes();
  rss_max_after = std::max(rss_max_after, rss_end);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  while (nav_sub.take()) {
  }
  // THEN memory is flat after the first 10 minutes
  std::printf(
      "soak: RSS %.1f MiB before the run, %.1f MiB at 10 min, %.1f MiB at the end, max %.1f MiB "
      "after 10 min: growth %+ld bytes (bound %ld)\n",
      rss_start / 1048576.0, rss_warm / 1048576.0, rss_end / 1048576.0, rss_max_after / 1048576.0,
      rss_max_after - rss_warm, static_cast<long>(kMaxGrowth_bytes));
  std::printf("soak: RSS by simulated minute (MiB):");
  for (const auto& [minute, rss] : rss_by_minute)
    if (minute % 10 == 0) std::printf(" %d:%.2f", minute, rss / 1048576.0);
  std::printf("\n");
  EXPECT_GT(rss_warm, 0);
  EXPECT_LT(rss_max_after - rss_warm, kMaxGrowth_bytes);

  // AND every topic balances: what was published reached its one reader or was counted as dropped
  auto totals = closed;
  for (const bus::Bus* b : {&sensors_bus, &gnss_bus, &cdgnss_bus, &vision_bus, &estimator_bus, &ground_bus})
    totals = sum(std::move(totals), b->counters());
  for (Deputy& k : deputies)
    if (k.bus) totals = sum(std::move(totals), k.bus->counters());
  for (const auto& [topic, c] : totals) {
    if (c.published == 0 && c.accepted == 0) continue;
    std::printf(
        "soak: %-16s published %9llu delivered %9llu dropped %llu (too_old %llu, overflow %llu), "
        "publish failed %llu, peers joined %llu left %llu\n",
        topic.c_str(), static_cast<unsigned long long>(c.published),
        static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.dropped()),
        static_cast<unsigned long long>(c.too_old), static_cast<unsigned long long>(c.queue_overflow),
        static_cast<unsigned long long>(c.publish_failed), static_cast<unsigned long long>(c.peers_joined),
        static_cast<unsigned long long>(c.peers_left));
    // queue_overflow is counted as accepted too (delivered, then the oldest queued sample discarded)
    EXPECT_EQ(c.published, c.accepted + c.dropped() - c.queue_overflow) << topic;
    EXPECT_EQ(c.publish_failed, 0u) << topic;
  }
  EXPECT_GT(status_seen, 0u);

  // AND the filter did not diverge
  std::printf(
      "soak: %zu nav/state; max |error| after 60 s: gyro bias [%.2f %.2f %.2f] deg/h, accel bias "
      "[%.3f %.3f %.3f] mg, attitude (h p r) [%.3f %.3f %.3f] deg, position %.2f m\n",
      nav_states, max_gyro.x() / core::kDeg_rad * 3600, max_gyro.y() / core::kDeg_rad * 3600,
      max_gyro.z() / core::kDeg_rad * 3600, max_accel.x() / 9.80665e-3, max_accel.y() / 9.80665e-3,
      max_accel.z() / 9.80665e-3, max_att.x(), max_att.y(), max_att.z(), max_position_m);
  EXPECT_GE(nav_states, static_cast<std::size_t>(s.duration_s * 0.99));
  EXPECT_EQ(non_finite, 0u);
  EXPECT_TRUE((max_gyro.array() < kGyroBound_radps.array()).all());
  EXPECT_TRUE((max_accel.array() < kAccelBound_mps2.array()).all());
  EXPECT_TRUE((max_att.array() < kAttBound_deg.array()).all());
  EXPECT_LT(max_position_m, 30.0);

  // AND the peers followed the joins and leaves, back to the chief alone at the end
  int joins = 0, kills = 0;
  for (const Deputy& k : deputies) {
    joins += k.joins;
    kills += k.kills;
  }
  std::printf(
      "soak: %d joins, %d leaves killed, %d closed; peers checked %zu times, %zu mismatches; "
      "deputies used: all joined at %zu of %zu nav/state, %zu outside a window; filter keeps %zu "
      "deputies' statistics\n",
      joins, kills, joins - kills, peer_checks, peer_mismatches, used_all, nav_states, used_outside,
      max_filter_deputies);
  EXPECT_GE(joins, 16);
  EXPECT_GT(kills, 0);
  EXPECT_LT(kills, joins);
  EXPECT_EQ(peer_mismatches, 0u);
  EXPECT_GT(peer_checks, 6000u);
  EXPECT_EQ(used_outside, 0u);
  EXPECT_GT(used_all, nav_states * 9 / 10);
  EXPECT_LE(max_filter_deputies, deputies.size());
  EXPECT_EQ(truth_sub.peers(), std::vector<std::string>{chief});
  std::printf("soak: wall time %.1f s for %.0f simulated s\n", wall_s, s.duration_s);
}

}  // namespace
}  // namespace coopnav::sim_live
