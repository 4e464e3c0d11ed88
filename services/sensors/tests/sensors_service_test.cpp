// The sensors service on the in-process bus and a step clock (GIVEN/WHEN/THEN): pacing, a
// restart that does not replay the past, a source going back in time, its status.
#include <gtest/gtest.h>

#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/services/sensors/node.hpp"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"

namespace coopnav::sensors_service {
namespace {

constexpr std::int64_t kStart_ns = 1'300'000'000'000'000'000;
constexpr std::int64_t kMs = 1'000'000;

// 10 s of a 100 Hz IMU, a 10 Hz compass and 10 Hz truth from kStart_ns.
Streams ten_seconds() {
  Streams s;
  for (int i = 0; i < 1000; ++i)
    s.imu.push_back({kStart_ns + i * 10 * kMs, Eigen::Vector3d(0, 0, -9.8), Eigen::Vector3d::Zero(),
                     10'000'000, static_cast<std::uint64_t>(i)});
  for (int i = 0; i < 100; ++i) {
    s.mag.push_back({kStart_ns + i * 100 * kMs, 0.5, 0.01, static_cast<std::uint64_t>(i)});
    TruthOut t;
    t.t_gps_ns = kStart_ns + i * 100 * kMs;
    t.has_biases = true;
    t.accel_bias_b_mps2 = Eigen::Vector3d(1e-3, 0, 0);
    s.truth.push_back(t);
  }
  return s;
}

bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock) {
  return bus::inproc::options(vehicle, clock, 5);
}

struct Ground {
  explicit Ground(bus::Bus& b)
      : imu(b, bus::topic::imu, {}, {}, 4096), mag(b, bus::topic::mag), truth(b, bus::topic::sim_truth) {}
  bus::Subscription<v1::ImuSample> imu;
  bus::Subscription<v1::MagSample> mag;
  bus::Subscription<v1::SimTruth> truth;
  std::size_t drain_imu() {
    std::size_t n = 0;
    while (imu.take()) ++n;
    return n;
  }
};

TEST(SensorsService, PublishesEachSampleWhenItsTimeComesAndSaysSo) {
  // GIVEN a chief's sensors at the start of its streams
  bus::StepClock clock(kStart_ns - 500 * kMs);
  bus::Bus chief(inproc("chief", clock)), ground_bus(inproc("ground", clock));
  Ground ground(ground_bus);
  SensorsCore core(ten_seconds(), {});
  NodeOptions options;
  options.software_version = "test";
  SensorsNode node(chief, core, options);
  // WHEN the clock is before the first sample THEN nothing goes out and the phase is waiting
  EXPECT_EQ(node.poll(clock.now_gps_ns()), 0u);
  EXPECT_EQ(core.phase(), Phase::waiting);
  // WHEN it is polled every 100 ms from 0 to 0.9 s THEN the 91 IMU samples, 10 compass headings
  // and 10 truths up to 0.9 s went out
  clock.set(kStart_ns);
  for (int i = 0; i < 10; ++i, clock.advance_by(100 * kMs)) node.poll(clock.now_gps_ns());
  EXPECT_EQ(ground.drain_imu(), 91u);
  std::size_t mags = 0;
  while (auto m = ground.mag.take()) {
    EXPECT_TRUE(m->message.has_heading());
    ++mags;
  }
  EXPECT_EQ(mags, 10u);
  auto t = ground.truth.take();
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(t->message.accel_bias_b_mps2().x(), 1e-3);
  EXPECT_EQ(core.phase(), Phase::streaming);
  // THEN a ground station joining now reads the service's phase from the latched status
  bus::Subscription<v1::VehicleStatus> status(ground_bus, bus::topic::vehicle_status);
  const auto s = status.take();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->message.phase(), "streaming");
  EXPECT_EQ(s->subject, "sensors");
}

TEST(SensorsService, RestartedServiceStartsAtThePresentWithoutReplayingThePast) {
  // GIVEN sensors that ran 3 s and were killed
  bus::StepClock clock(kStart_ns);
  bus::Bus ground_bus(inproc("ground", clock));
  Ground ground(ground_bus);
  {
    bus::Bus chief(inproc("chief", clock));
    SensorsCore core(ten_seconds(), {});
    SensorsNode node(chief, core);
    for (int i = 0; i < 30; ++i, clock.advance_by(100 * kMs)) node.poll(clock.now_gps_ns());
    bus::inproc::kill(chief);
  }
  EXPECT_EQ(ground.drain_imu(), 291u);  // 0 .. 2.90 s
  // WHEN a new process starts 2 s later (at 5 s), skipping what is older than 1 s
  clock.advance_by(2'000 * kMs);
  bus::Bus chief(inproc("chief", clock));
  SensorsCore core(ten_seconds(), {});
  SensorsNode node(chief, core);
  node.poll(clock.now_gps_ns());
  // THEN it hands out the last second only, and counts what it skipped
  EXPECT_EQ(ground.drain_imu(), 101u);  // 4.00 .. 5.00 s
  EXPECT_EQ(core.skipped(), 400u + 40u + 40u);
}

TEST(SensorsService, SourceGoingBackInTimeIsRefusedSampleBySample) {
  // GIVEN a stream with one sample repeated and one from the past
  Streams s = ten_seconds();
  s.imu.insert(s.imu.begin() + 50, s.imu[49]);
  ImuOut back = s.imu[10];
  s.imu.insert(s.imu.begin() + 80, back);
  bus::StepClock clock(kStart_ns);
  bus::Bus chief(inproc("chief", clock)), ground_bus(inproc("ground", clock));
  Ground ground(ground_bus);
  SensorsCore core(std::move(s), {});
  SensorsNode node(chief, core);
  // WHEN one second is handed out
  clock.advance_by(1'000 * kMs);
  node.poll(clock.now_gps_ns());
  // THEN the two are refused under sensors.time_backwards, the rest published in order
  EXPECT_EQ(ground.drain_imu(), 101u);
  ASSERT_EQ(core.rejections().size(), 1u);
  EXPECT_EQ(core.rejections()[0].first, "sensors.time_backwards");
  EXPECT_EQ(core.rejections()[0].second, 2u);
}

TEST(SensorsService, EndsAtItsEndAndReportsStopping) {
  // GIVEN a run that ends at 2 s
  bus::StepClock clock(kStart_ns);
  bus::Bus chief(inproc("chief", clock)), ground_bus(inproc("ground", clock));
  Ground ground(ground_bus);
  CoreConfig c;
  c.end_gps_ns = kStart_ns + 2'000 * kMs;
  c.skip_older_than_ns = 10'000 * kMs;  // a replay from the start of its log
  SensorsCore core(ten_seconds(), c);
  SensorsNode node(chief, core);
  // WHEN the clock jumps to 5 s
  clock.set(kStart_ns + 5'000 * kMs);
  node.poll(clock.now_gps_ns());
  // THEN it handed out nothing after its end and is done
  EXPECT_EQ(ground.drain_imu(), 201u);
  EXPECT_EQ(core.phase(), Phase::done);
  node.publish_status(clock.now_gps_ns(), true);
  bus::Subscription<v1::VehicleStatus> status(ground_bus, bus::topic::vehicle_status);
  const auto st = status.take();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->message.state(), v1::SERVICE_STATE_STOPPING);
  EXPECT_EQ(st->message.phase(), "done");
}

}  // namespace
}  // namespace coopnav::sensors_service
