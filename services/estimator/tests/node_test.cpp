// The estimator service on the in-process bus and a step clock (GIVEN/WHEN/THEN): what it
// subscribes, what it publishes, and what it does with bad traffic, joins, leaves and restarts.
#include "coopnav/services/estimator/node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "bus_state.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "static_chief.hpp"

namespace coopnav::estimator_service {
namespace {

using testing::kImuDt_ns;
using testing::kStart_ns;

void set(v1::Vector3* v, const Eigen::Vector3d& e) {
  v->set_x(e.x());
  v->set_y(e.y());
  v->set_z(e.z());
}

bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock, int domain = 3) {
  return bus::inproc::options(vehicle, clock, domain);
}

// The chief's sensors as another participant: imu at 100 Hz, compass and fix at 10 Hz.
struct ChiefSensors {
  explicit ChiefSensors(bus::Bus& bus)
      : imu(bus, bus::topic::imu), mag(bus, bus::topic::mag), fix(bus, bus::topic::gnss_fix) {}
  void publish(const testing::StaticChief& chief, std::int64_t t_ns) {
    const auto s = chief.imu(t_ns);
    v1::ImuSample m;
    m.mutable_header()->set_t_gps_ns(t_ns);
    set(m.mutable_rates()->mutable_specific_force_b_mps2(), s.specific_force_b_mps2);
    set(m.mutable_rates()->mutable_angular_rate_b_radps(), s.angular_rate_b_radps);
    imu.publish(m);
    if ((t_ns - kStart_ns) % 100'000'000 != 0) return;
    v1::MagSample g;
    g.mutable_header()->set_t_gps_ns(t_ns);
    g.set_has_heading(true);
    g.set_magnetic_heading_rad(chief.heading_rad);
    g.set_magnetic_heading_sigma_rad(1.0 * core::kDeg_rad);
    mag.publish(g);
    v1::GnssFix f;
    f.mutable_header()->set_t_gps_ns(t_ns);
    f.set_status(v1::FIX_STATUS_SINGLE);
    f.mutable_position()->set_lat_rad(chief.lat_rad);
    f.mutable_position()->set_lon_rad(chief.lon_rad);
    f.mutable_position()->set_height_m(chief.height_m);
    for (int i = 0; i < 6; ++i)
      f.mutable_position_cov_ned_m2()->add_upper(i == 0 || i == 3 || i == 5 ? 4.0 : 0.0);
    set(f.mutable_v_ned_mps(), Eigen::Vector3d::Zero());
    fix.publish(f);
  }
  bus::Publisher<v1::ImuSample> imu;
  bus::Publisher<v1::MagSample> mag;
  bus::Publisher<v1::GnssFix> fix;
};

// One chief: its sensors and its estimator service on one domain, stepped every 100 ms.
class EstimatorOnTheBus : public ::testing::Test {
 protected:
  void SetUp() override { start_estimator(); }
  void start_estimator() {
    estimator_bus = std::make_unique<bus::Bus>(inproc("chief", clock));
    core = std::make_unique<EstimatorCore>(testing::sensor_config());
    node = std::make_unique<EstimatorNode>(*estimator_bus, *core);
  }
  void stop_estimator() {
    node.reset();
    core.reset();
    estimator_bus.reset();
  }
  // Runs the swarm for `seconds` of simulated time; returns the nav/state messages published.
  std::vector<v1::NavState> run(double seconds) {
    std::vector<v1::NavState> out;
    const std::int64_t end_ns = clock.now_gps_ns() + static_cast<std::int64_t>(seconds * 1e9);
    while (clock.now_gps_ns() < end_ns) {
      sensors.publish(chief, clock.now_gps_ns());
      if ((clock.now_gps_ns() - kStart_ns) % 100'000'000 == 0 && node) {
        for (const auto& m : node->poll(clock.now_gps_ns())) out.push_back(m);
        bus::inproc::check_deadlines(3);
      }
      clock.advance_by(kImuDt_ns);
    }
    return out;
  }

  bus::StepClock clock{kStart_ns};
  testing::StaticChief chief;
  bus::Bus sensors_bus{inproc("chief", clock)};
  ChiefSensors sensors{sensors_bus};
  bus::Bus ground{inproc("ground", clock)};
  bus::Subscription<v1::NavState> nav_seen{ground, bus::topic::nav_state};
  std::unique_ptr<bus::Bus> estimator_bus;
  std::unique_ptr<EstimatorCore> core;
  std::unique_ptr<EstimatorNode> node;
};

TEST_F(EstimatorOnTheBus, SubscribesNoSimulatorTopic) {
  // GIVEN the estimator service as a vehicle runs it; THEN none of its topics is a sim/ topic
  const auto topics = node->subscribed_topics();
  EXPECT_FALSE(topics.empty());
  for (const std::string& t : topics) EXPECT_EQ(t.find("sim/"), std::string::npos) << t;
  EXPECT_NE(std::find(topics.begin(), topics.end(), std::string(bus::topic::gnss_fix)), topics.end());
}

TEST_F(EstimatorOnTheBus, AlignsAndPublishesNavStateAtItsRateAndItsPhaseOnVehicleStatus) {
  // WHEN 6 s of the chief's sensors pass
  const auto published = run(6.0);
  // THEN nav/state reaches the ground at 2 Hz once aligned, and the status says navigating
  EXPECT_EQ(core->phase(), Phase::navigating);
  ASSERT_GE(published.size(), 6u);
  std::size_t seen = 0;
  while (nav_seen.take()) ++seen;
  EXPECT_EQ(seen, published.size());
  EXPECT_EQ(published.back().mode(), v1::NAV_MODE_NAVIGATING);
  // A ground station that joins now gets the latched status with the phase and since when.
  bus::Subscription<v1::VehicleStatus> status(ground, bus::topic::vehicle_status);
  const auto got = status.take();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->subject, "estimator");
  EXPECT_EQ(got->message.phase(), "navigating");
  EXPECT_GT(got->message.phase_since_gps_ns(), kStart_ns);
  EXPECT_EQ(got->message.state(), v1::SERVICE_STATE_RUNNING);
  EXPECT_EQ(got->message.dds_vendor(), "inproc");
}

TEST_F(EstimatorOnTheBus, MalformedAndForeignMessagesAreCountedByReasonInTheStatus) {
  // GIVEN a navigating estimator
  run(4.0);
  // WHEN a rogue participant sends garbage on imu, and a deputy sends its own imu and mag and a
  // baseline (which only the chief computes)
  bus::Bus rogue(inproc("rogue", clock));
  auto raw = rogue.state()->participant->create_writer(bus::find_topic(bus::topic::imu));
  const std::string garbage = "\x08\x96\x01 not a protobuf";
  for (std::uint64_t seq = 1; seq <= 3; ++seq)
    raw->write("rogue", "", seq, clock.now_gps_ns(), reinterpret_cast<const std::uint8_t*>(garbage.data()),
               garbage.size());
  bus::Bus deputy(inproc("deputy1", clock));
  ChiefSensors deputy_sensors(deputy);
  deputy_sensors.publish(chief, clock.now_gps_ns());  // imu and mag of another vehicle
  bus::Publisher<v1::CdgnssBaseline> baseline(deputy, bus::topic::cdgnss_baseline);
  v1::CdgnssBaseline b;
  b.mutable_header()->set_t_gps_ns(clock.now_gps_ns());
  b.set_deputy("deputy1");
  baseline.publish(b);
  run(1.1);
  // THEN the decode failures and the foreign samples are in vehicle/status under their reasons
  const ReasonCounts r = node->all_rejections();
  EXPECT_EQ(r.of("bus.decode_failed"), 3u);
  EXPECT_EQ(r.of("estimator.wrong_vehicle"), 3u);  // deputy1's imu and mag, its baseline
  bus::Subscription<v1::VehicleStatus> status(ground, bus::topic::vehicle_status);
  const auto got = status.take();
  ASSERT_TRUE(got);
  bool decode_failed = false;
  for (const auto& rc : got->message.rejections())
    if (rc.reason() == "bus.decode_failed" && rc.count() == 3) decode_failed = true;
  EXPECT_TRUE(decode_failed) << got->message.DebugString();
}

TEST_F(EstimatorOnTheBus, RestartedEstimatorAlignsAgainAndTheGroundSeesItLeaveAndJoin) {
  // GIVEN a navigating estimator heard by the ground
  run(4.0);
  ASSERT_EQ(core->phase(), Phase::navigating);
  (void)nav_seen.take_peer_events();
  // WHEN its process stops and a new one starts a second later
  stop_estimator();
  auto events = nav_seen.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].reason, bus::LeftReason::writer_gone);
  run(1.0);
  start_estimator();
  // THEN the new one levels from scratch and navigates within its window, and the ground hears it
  run(0.5);
  EXPECT_EQ(core->phase(), Phase::levelling);
  run(3.0);
  EXPECT_EQ(core->phase(), Phase::navigating);
  events = nav_seen.take_peer_events();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].change, bus::PeerChange::joined);
}

TEST_F(EstimatorOnTheBus, KilledSensorsStallTheEstimatorWhichAlignsAgainWhenTheyReturn) {
  // GIVEN a navigating estimator
  run(4.0);
  ASSERT_EQ(core->phase(), Phase::navigating);
  // WHEN the sensors' process is killed for 7 s (beyond the filter's 5 s IMU limit), then restarted
  bus::inproc::kill(sensors_bus);
  const std::int64_t t_kill = clock.now_gps_ns();
  while (clock.now_gps_ns() < t_kill + 7'000'000'000) {
    if ((clock.now_gps_ns() - kStart_ns) % 100'000'000 == 0) node->poll(clock.now_gps_ns());
    clock.advance_by(kImuDt_ns);
  }
  bus::Bus restarted(inproc("chief", clock));
  ChiefSensors fresh(restarted);
  const std::int64_t end_ns = clock.now_gps_ns() + 4'000'000'000;
  bool stalled = false;
  for (; clock.now_gps_ns() < end_ns; clock.advance_by(kImuDt_ns)) {
    fresh.publish(chief, clock.now_gps_ns());
    if ((clock.now_gps_ns() - kStart_ns) % 100'000'000 != 0) continue;
    node->poll(clock.now_gps_ns());
    for (const auto& e : core->take_events())
      if (e.find("-> stalled") != std::string::npos) stalled = true;
  }
  // THEN it stalled on the gap and navigates again from the restarted sensors
  EXPECT_TRUE(stalled);
  EXPECT_EQ(core->realignments(), 1u);
  EXPECT_EQ(core->phase(), Phase::navigating);
}

}  // namespace
}  // namespace coopnav::estimator_service
