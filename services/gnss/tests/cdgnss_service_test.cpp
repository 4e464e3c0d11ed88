// The chief's CDGNSS service on the in-process bus and a step clock (GIVEN/WHEN/THEN): deputies'
// real simulated raw observables through RTKLIB, deputies joining and leaving, restarts, bad
// and hostile traffic, clock jumps, more deputies than the engine takes.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>

#include "bus_state.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/services/gnss/cdgnss_node.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "on_the_bus.hpp"

namespace coopnav::gnss_service {
namespace {

constexpr int kDomain = 7;
constexpr std::int64_t kEpoch_ns = 200'000'000;  // 5 Hz
const gnss::GpsTimeNs kStart_ns = gnss::gps_time_from_week_tow(2244, 36030.0);

bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock) {
  return testing::inproc(vehicle, clock, kDomain);
}

// A deputy as another participant: its own receiver in the shared sky, publishing gnss/raw.
struct Deputy {
  Deputy(const std::string& name, const bus::StepClock& clock, int rx, Eigen::Vector3d offset)
      : bus(std::make_unique<bus::Bus>(inproc(name, clock))),
        raw(*bus, bus::topic::gnss_raw),
        rx(rx),
        r_sd_ned_m(offset) {}
  std::unique_ptr<bus::Bus> bus;
  bus::Publisher<v1::GnssRawEpoch> raw;
  int rx;
  Eigen::Vector3d r_sd_ned_m;  // truth: chief -> deputy, NED
  gnss::ObservationEpoch last;
  bool transmitting = true;
};

class CdgnssOnTheBus : public ::testing::Test {
 protected:
  void SetUp() override {
    gnss::ObservableSimOptions o;
    o.seed = 5;
    sky = std::make_unique<gnss::ObservableSimulator>(nav, o);
    chief_rx = sky->add_receiver();
    start_service();
  }
  void start_service(int max_deputies = 8) {
    CdgnssConfig c;
    c.chief = "chief";
    c.engine.frequencies = 1;
    c.max_deputies = max_deputies;
    c.stale_after_ns = 2'000'000'000;
    chief_bus = std::make_unique<bus::Bus>(inproc("chief", clock));
    core = std::make_unique<CdgnssCore>(nav, c);
    node = std::make_unique<CdgnssNode>(*chief_bus, *core);
  }
  void stop_service() {
    node.reset();
    core.reset();
    chief_bus.reset();
  }
  Deputy& add_deputy(const std::string& name, const Eigen::Vector3d& offset_ned_m) {
    auto d = std::make_unique<Deputy>(name, clock, sky->add_receiver(), offset_ned_m);
    return *deputies.emplace(name, std::move(d)).first->second;
  }
  // The chief flies north at 5 m/s; its deputies hold their offsets.
  Eigen::Vector3d chief_ned_m(std::int64_t t_ns) const {
    return {5.0 * static_cast<double>(t_ns - kStart_ns) * 1e-9, 0, 0};
  }

  // One epoch of every receiver, then a poll of the service; the clock moves one epoch on.
  void epoch() {
    const std::int64_t t = clock.now_gps_ns();
    const Eigen::Vector3d v = C * Eigen::Vector3d(5.0, 0.0, 0.0);
    if (node) node->own_epoch(sky->observe(chief_rx, t, start + C * chief_ned_m(t), v, 2));
    for (auto& [name, d] : deputies) {
      if (!d->transmitting) continue;
      d->last = sky->observe(d->rx, t, start + C * (chief_ned_m(t) + d->r_sd_ned_m), v, 1);
      if (tamper) {
        gnss::ObservationEpoch e = d->last;
        tamper(e);
        publish(*d, e);
        continue;
      }
      publish(*d, d->last);
    }
    if (node)
      for (const auto& b : node->poll(t)) baselines[b.deputy].push_back(b.baseline);
    bus::inproc::check_deadlines(kDomain);
    clock.advance_by(kEpoch_ns);
  }
  void run(double seconds) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds * 1e9 / kEpoch_ns)); ++k) epoch();
  }
  static void publish(Deputy& d, const gnss::ObservationEpoch& e) {
    v1::GnssRawEpoch m;
    services::to_message(e, m);
    d.raw.publish(m);
  }
  // The latest fixed or float baseline of `deputy` minus its truth.
  double last_error_m(const std::string& deputy) {
    const auto& b = baselines.at(deputy);
    return (b.back().r_sd_ned_m - deputies.at(deputy)->r_sd_ned_m).norm();
  }
  std::optional<v1::VehicleStatus> cdgnss_status() {
    bus::Subscription<v1::VehicleStatus> status(ground, bus::topic::vehicle_status);
    while (auto s = status.take())
      if (s->subject == "cdgnss") return s->message;
    return std::nullopt;
  }
  static std::uint64_t reason(const v1::VehicleStatus& s, const std::string& id) {
    for (const auto& r : s.rejections())
      if (r.reason() == id) return r.count();
    return 0;
  }
  std::size_t count(DeputyEvent::Kind kind, const std::string& deputy) {
    for (auto& e : core->take_events()) events.push_back(e);
    std::size_t n = 0;
    for (const auto& e : events) n += e.kind == kind && e.deputy == deputy;
    return n;
  }

  bus::StepClock clock{kStart_ns};
  gnss::NavigationData nav = gnss::make_nominal_constellation(kStart_ns, 2.0);
  std::unique_ptr<gnss::ObservableSimulator> sky;
  int chief_rx = 0;
  const Eigen::Vector3d start{4157177.0658, 671230.4766, 4774767.0311};  // Stuttgart
  const Eigen::Matrix3d C = core::C_en(core::deg_to_rad(48.780735783), core::deg_to_rad(9.171992250));
  std::map<std::string, std::unique_ptr<Deputy>> deputies;
  std::map<std::string, std::vector<gnss::CdgnssBaseline>> baselines;
  std::vector<DeputyEvent> events;
  std::function<void(gnss::ObservationEpoch&)> tamper;  // applied to the deputies' next epochs
  bus::Bus ground{inproc("ground", clock)};
  bus::Subscription<v1::CdgnssBaseline> baselines_seen{ground, bus::topic::cdgnss_baseline, {}, {}, 4096};
  std::unique_ptr<bus::Bus> chief_bus;
  std::unique_ptr<CdgnssCore> core;
  std::unique_ptr<CdgnssNode> node;
};

TEST_F(CdgnssOnTheBus, DeputiesDiscoveredFromTheirDataGetBaselinesCloseToTheTruth) {
  // GIVEN two deputies 60 m east and 40 m north of the chief
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  add_deputy("deputy2", {40.0, -10.0, 2.0});
  // WHEN 30 s of raw observables pass
  run(30.0);
  // THEN each has its engine and its baselines on the bus, the latest within centimetres
  EXPECT_EQ(core->deputies(), (std::vector<std::string>{"deputy1", "deputy2"}));
  for (const std::string d : {"deputy1", "deputy2"}) {
    ASSERT_GT(baselines[d].size(), 100u) << d;
    EXPECT_EQ(baselines[d].back().status, gnss::FixStatus::fixed) << d;
    EXPECT_LT(last_error_m(d), 0.05) << d;
  }
  std::size_t seen = 0;
  while (baselines_seen.take()) ++seen;
  EXPECT_EQ(seen, node->published());
  // and vehicle/status says solving, since the first deputy's epoch
  const auto s = cdgnss_status();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->phase(), "solving");
  EXPECT_EQ(s->phase_since_gps_ns(), kStart_ns);
  EXPECT_EQ(s->state(), v1::SERVICE_STATE_RUNNING);
}

TEST_F(CdgnssOnTheBus, DeputyJoiningAndLeavingMidRunCreatesAndDropsItsEngine) {
  // GIVEN one deputy, and the chief alone before it
  EXPECT_EQ(core->phase(), CdgnssPhase::waiting_for_chief);
  run(1.0);
  EXPECT_EQ(core->phase(), CdgnssPhase::waiting_for_deputies);
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  run(4.0);
  // WHEN a second joins, and the first falls silent (its process killed)
  add_deputy("deputy2", {40.0, -10.0, 2.0});
  run(1.0);
  EXPECT_EQ(count(DeputyEvent::Kind::created, "deputy2"), 1u);
  deputies.at("deputy1")->transmitting = false;
  bus::inproc::kill(*deputies.at("deputy1")->bus);
  run(1.8);
  EXPECT_EQ(core->deputies().size(), 2u);  // not yet: the timeout is 2 s
  run(0.6);
  // THEN its engine is dropped after the timeout, with its baseline count, and the other stays
  EXPECT_EQ(count(DeputyEvent::Kind::dropped, "deputy1"), 1u);
  EXPECT_EQ(core->deputies(), std::vector<std::string>{"deputy2"});
  EXPECT_EQ(core->engines_dropped(), 1u);
  // WHEN it comes back, a new engine is created for it
  deputies.erase("deputy1");
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  run(1.0);
  EXPECT_EQ(count(DeputyEvent::Kind::created, "deputy1"), 2u);
  EXPECT_EQ(core->engines_created(), 3u);
}

TEST_F(CdgnssOnTheBus, RestartedServiceRediscoversItsDeputiesAndSolvesAgain) {
  // GIVEN a solving chief
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  run(5.0);
  ASSERT_FALSE(baselines["deputy1"].empty());
  // WHEN its process stops for 2 s and starts again
  stop_service();
  run(2.0);
  baselines.clear();
  start_service();
  run(8.0);
  // THEN the new one finds the deputy from its next epoch and publishes baselines again
  EXPECT_EQ(core->engines_created(), 1u);
  ASSERT_GT(baselines["deputy1"].size(), 20u);
  EXPECT_LT(last_error_m("deputy1"), 0.5);
  EXPECT_EQ(core->phase(), CdgnssPhase::solving);
}

TEST_F(CdgnssOnTheBus, StaleLateOutOfOrderDuplicatedAndNonFiniteEpochsAreCountedByReason) {
  // GIVEN a solving chief with one deputy
  Deputy& d = add_deputy("deputy1", {0.0, 60.0, -3.0});
  run(4.0);
  const std::size_t before = baselines["deputy1"].size();
  // WHEN the deputy's link repeats its last epoch, replays an older one, sends one from 3 s
  // ago, floods a copy 1 ms later, and an epoch with NaN and Inf observables
  gnss::ObservationEpoch old = d.last;
  publish(d, d.last);
  old.t_gps_ns -= kEpoch_ns;
  publish(d, old);
  old.t_gps_ns = clock.now_gps_ns() - 3'000'000'000;
  publish(d, old);
  gnss::ObservationEpoch flood = d.last;
  flood.t_gps_ns += 1'000'000;
  publish(d, flood);
  node->poll(clock.now_gps_ns());
  run(0.2);
  tamper = [](gnss::ObservationEpoch& bad) {
    bad.satellites.at(0).signals.at(0).pseudorange_m = std::numeric_limits<double>::quiet_NaN();
    bad.satellites.at(1).signals.at(0).carrier_phase_cycles = std::numeric_limits<double>::infinity();
  };
  run(0.2);
  tamper = {};
  run(1.0);
  // THEN each is refused under its reason, in vehicle/status too, and the baselines go on
  const ReasonCounts r = node->all_rejections();
  EXPECT_EQ(r.of("cdgnss.duplicate_epoch"), 1u);
  EXPECT_EQ(r.of("cdgnss.out_of_order"), 1u);
  EXPECT_EQ(r.of("cdgnss.stale_epoch"), 1u);
  EXPECT_EQ(r.of("cdgnss.flood"), 1u);
  EXPECT_GE(r.of("cdgnss.bad_signal") + r.of("cdgnss.unusable_signal"), 2u);
  EXPECT_GT(baselines["deputy1"].size(), before + 4);
  node->publish_status(clock.now_gps_ns());
  const auto s = cdgnss_status();
  ASSERT_TRUE(s);
  EXPECT_EQ(reason(*s, "cdgnss.stale_epoch"), 1u);
  EXPECT_EQ(reason(*s, "cdgnss.duplicate_epoch"), 1u);
}

TEST_F(CdgnssOnTheBus, GarbageAndAFloodingDeputyAreCountedAndTheOthersKeepSolving) {
  // GIVEN two deputies
  Deputy& noisy = add_deputy("deputy1", {0.0, 60.0, -3.0});
  add_deputy("deputy2", {40.0, -10.0, 2.0});
  run(3.0);
  const std::size_t before = baselines["deputy2"].size();
  // WHEN a rogue sends bytes that are no protobuf, and deputy1 floods 3000 epochs at once
  bus::Bus rogue(inproc("rogue", clock));
  auto writer = rogue.state()->participant->create_writer(bus::find_topic(bus::topic::gnss_raw));
  const std::string garbage = "\x08\x96\x01 not a protobuf";
  for (std::uint64_t seq = 1; seq <= 3; ++seq)
    writer->write("rogue", "", seq, clock.now_gps_ns(), reinterpret_cast<const std::uint8_t*>(garbage.data()),
                  garbage.size());
  gnss::ObservationEpoch e = noisy.last;
  for (int i = 1; i <= 3000; ++i) {
    e.t_gps_ns = noisy.last.t_gps_ns + i * 50'000;  // 20 kHz
    publish(noisy, e);
  }
  run(2.0);
  // THEN the garbage is bus.decode_failed, the flood overflows the queue and what got through is
  // cdgnss.flood; deputy2's baselines go on
  const ReasonCounts r = node->all_rejections();
  EXPECT_EQ(r.of("bus.decode_failed"), 3u);
  EXPECT_GT(r.of("bus.queue_overflow"), 1000u);
  EXPECT_GT(r.of("cdgnss.flood"), 500u);
  EXPECT_GE(baselines["deputy2"].size(), before + 9);
}

TEST_F(CdgnssOnTheBus, SecondVehicleClaimingTheChiefsIdIsRefusedNeverUsed) {
  // GIVEN a solving chief that publishes its own gnss/raw (its echo is not an impostor)
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  bus::Publisher<v1::GnssRawEpoch> own_raw(*chief_bus, bus::topic::gnss_raw);
  run(3.0);
  // WHEN a second participant publishes gnss/raw as "chief" (and the chief its own)
  Deputy impostor("chief", clock, sky->add_receiver(), {10.0, 10.0, 0.0});
  for (int k = 0; k < 10; ++k) {
    const std::int64_t t = clock.now_gps_ns();
    const auto e = sky->observe(impostor.rx, t, start + C * chief_ned_m(t), Eigen::Vector3d::Zero(), 1);
    publish(impostor, e);
    gnss::ObservationEpoch own = e;
    own.t_gps_ns = t + 1;
    node->own_published(own.t_gps_ns, own.satellites.size());
    v1::GnssRawEpoch m;
    services::to_message(own, m);
    own_raw.publish(m);
    epoch();
  }
  // THEN each of its epochs is refused under cdgnss.chief_id_claimed, no engine is made for it
  EXPECT_EQ(node->all_rejections().of("cdgnss.chief_id_claimed"), 10u);
  EXPECT_EQ(core->deputies(), std::vector<std::string>{"deputy1"});
  EXPECT_LT(last_error_m("deputy1"), 0.5);
}

TEST_F(CdgnssOnTheBus, MoreDeputiesThanTheLimitAreRefusedUntilASlotFrees) {
  // GIVEN a chief that takes at most two deputies, and three
  stop_service();
  start_service(2);
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  add_deputy("deputy2", {40.0, -10.0, 2.0});
  add_deputy("deputy3", {-30.0, 20.0, 0.0});
  // WHEN they transmit
  run(2.0);
  // THEN the third is refused epoch by epoch as cdgnss.over_capacity, reported once
  EXPECT_EQ(core->deputies(), (std::vector<std::string>{"deputy1", "deputy2"}));
  EXPECT_EQ(node->all_rejections().of("cdgnss.over_capacity"), 10u);
  EXPECT_EQ(count(DeputyEvent::Kind::over_capacity, "deputy3"), 1u);
  EXPECT_TRUE(baselines["deputy3"].empty());
  // WHEN deputy1 leaves, THEN deputy3 gets its slot after the timeout
  deputies.at("deputy1")->transmitting = false;
  run(3.0);
  EXPECT_EQ(core->deputies(), (std::vector<std::string>{"deputy2", "deputy3"}));
  EXPECT_FALSE(baselines["deputy3"].empty());
}

TEST_F(CdgnssOnTheBus, ClockJumpsDropSilentEnginesForwardAndAreCountedBackward) {
  // GIVEN a solving chief
  add_deputy("deputy1", {0.0, 60.0, -3.0});
  run(3.0);
  // WHEN the run clock jumps back 10 s (deputies' epochs now from the future) and then forward
  clock.set(clock.now_gps_ns() - 10'000'000'000);
  node->poll(clock.now_gps_ns());
  // THEN the jump back is counted and no engine is dropped for it
  EXPECT_EQ(node->all_rejections().of("cdgnss.clock_backwards"), 1u);
  EXPECT_EQ(core->deputies().size(), 1u);
  clock.set(clock.now_gps_ns() + 10'000'000'000 + 3'600'000'000'000);
  // an hour later: the chief and deputy epochs before it are beyond the stale limit
  node->poll(clock.now_gps_ns());
  EXPECT_EQ(core->deputies().size(), 0u);
  EXPECT_EQ(core->phase(), CdgnssPhase::waiting_for_chief);
  EXPECT_EQ(core->engines_dropped(), 1u);
}

}  // namespace
}  // namespace coopnav::gnss_service
