// The in-process backend on a step clock: the QoS semantics the services rely on
// (latched last value for late joiners, reliable and ordered delivery, deadlines,
// writer gone, liveliness lost) without DDS, deterministically.
#include "coopnav/bus/inproc.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/nav_state.pb.h"

namespace coopnav::bus {
namespace {

constexpr std::int64_t kStart_ns = 1'400'000'000'000'000'000;
constexpr std::int64_t kMs = 1'000'000;

class InprocBus : public ::testing::Test {
 protected:
  BusOptions options(const std::string& vehicle, int domain = 7) const {
    BusOptions o;
    o.vendor = Vendor::inproc;
    o.domain = domain;
    o.vehicle = vehicle;
    o.now_gps_ns = clock.source();
    return o;
  }
  v1::NavState nav() const {
    v1::NavState m;
    m.mutable_header()->set_t_gps_ns(clock.now_gps_ns());
    return m;
  }
  StepClock clock{kStart_ns};
};

TEST_F(InprocBus, DeliversEverySampleInWriteOrderInsideTheWrite) {
  // GIVEN a reader and a writer on two buses of one domain
  Bus chief(options("chief")), deputy(options("deputy1"));
  Subscription<v1::ImuSample> sub(chief, topic::imu, {}, {}, 4096);
  Publisher<v1::ImuSample> pub(deputy, topic::imu);
  EXPECT_EQ(pub.matched_readers(), 1u);
  EXPECT_EQ(sub.matched_writers(), 1u);
  // WHEN 2000 best-effort samples are written
  for (int i = 0; i < 2000; ++i) {
    v1::ImuSample s;
    s.mutable_header()->set_t_gps_ns(clock.now_gps_ns());
    ASSERT_EQ(pub.publish(s), PublishResult::ok);
    clock.advance_by(5 * kMs);
  }
  // THEN every one has arrived already, in order, none dropped
  for (std::uint64_t seq = 1; seq <= 2000; ++seq) {
    auto got = sub.take();
    ASSERT_TRUE(got) << seq;
    EXPECT_EQ(got->seq, seq);
    EXPECT_EQ(got->vehicle, "deputy1");
  }
  EXPECT_FALSE(sub.take());
  EXPECT_EQ(sub.counters().dropped(), 0u);
}

TEST_F(InprocBus, LateJoinerGetsTheLastValueOfEachLatchedInstance) {
  // GIVEN a writer that latched two ephemerides, the first one twice
  Bus deputy(options("deputy1"));
  Publisher<v1::GnssEphemeris> pub(deputy, topic::gnss_ephemeris);
  for (const char* subject : {"G05", "G05", "G07"}) {
    v1::GnssEphemeris e;
    e.mutable_header()->set_t_gps_ns(clock.now_gps_ns());
    ASSERT_EQ(pub.publish(e, subject), PublishResult::ok);
  }
  // WHEN a reader joins afterwards
  Bus chief(options("chief"));
  Subscription<v1::GnssEphemeris> sub(chief, topic::gnss_ephemeris);
  // THEN it has the last sample of each instance (keep last 1), and nothing of a volatile topic
  std::vector<std::pair<std::string, std::uint64_t>> got;
  while (auto m = sub.take()) got.emplace_back(m->subject, m->seq);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], (std::pair<std::string, std::uint64_t>{"G05", 2}));
  EXPECT_EQ(got[1], (std::pair<std::string, std::uint64_t>{"G07", 3}));
  Publisher<v1::NavState> nav_pub(deputy, topic::nav_state);
  auto m = nav();
  ASSERT_EQ(nav_pub.publish(m), PublishResult::ok);
  Subscription<v1::NavState> late_nav(chief, topic::nav_state);
  EXPECT_FALSE(late_nav.take());
}

TEST_F(InprocBus, SilentInstanceTimesOutOnTheStepClockAndRejoinsWithData) {
  // GIVEN a deputy whose nav/state was heard
  Bus chief(options("chief")), deputy(options("deputy1"));
  Subscription<v1::NavState> sub(chief, topic::nav_state);
  Publisher<v1::NavState> pub(deputy, topic::nav_state);
  auto m = nav();
  ASSERT_EQ(pub.publish(m), PublishResult::ok);
  auto events = sub.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].change, PeerChange::joined);
  // WHEN the clock passes just under the deadline: nothing
  const std::int64_t deadline_ns = find_topic(topic::nav_state).deadline_ns;
  clock.advance_by(deadline_ns);
  inproc::check_deadlines(7);
  EXPECT_TRUE(sub.take_peer_events().empty());
  // WHEN it passes the deadline: data_timeout, once
  clock.advance_by(1);
  inproc::check_deadlines(7);
  inproc::check_deadlines(7);
  events = sub.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].change, PeerChange::left);
  EXPECT_EQ(events[0].reason, LeftReason::data_timeout);
  EXPECT_EQ(events[0].t_gps_ns, clock.now_gps_ns());
  // THEN data again: joined again
  m = nav();
  ASSERT_EQ(pub.publish(m), PublishResult::ok);
  events = sub.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].change, PeerChange::joined);
}

TEST_F(InprocBus, DeletedWriterIsGoneAtOnce) {
  Bus chief(options("chief"));
  Subscription<v1::NavState> sub(chief, topic::nav_state);
  {
    Bus deputy(options("deputy1"));
    Publisher<v1::NavState> pub(deputy, topic::nav_state);
    auto m = nav();
    ASSERT_EQ(pub.publish(m), PublishResult::ok);
    (void)sub.take_peer_events();
  }
  const auto events = sub.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].reason, LeftReason::writer_gone);
  EXPECT_TRUE(sub.peers().empty());
  EXPECT_EQ(sub.matched_writers(), 0u);
}

TEST_F(InprocBus, KilledParticipantLosesLivelinessAndIsHeardNoMore) {
  // GIVEN a deputy that latched an ephemeris and streams nav/state
  Bus chief(options("chief"));
  Subscription<v1::NavState> sub(chief, topic::nav_state);
  auto deputy = std::make_unique<Bus>(options("deputy1"));
  auto pub = std::make_unique<Publisher<v1::NavState>>(*deputy, topic::nav_state);
  Publisher<v1::GnssEphemeris> eph(*deputy, topic::gnss_ephemeris);
  v1::GnssEphemeris e;
  e.mutable_header()->set_t_gps_ns(clock.now_gps_ns());
  ASSERT_EQ(eph.publish(e, "G05"), PublishResult::ok);
  auto m = nav();
  ASSERT_EQ(pub->publish(m), PublishResult::ok);
  (void)sub.take_peer_events();
  ASSERT_TRUE(sub.take());
  // WHEN its process is killed
  inproc::kill(*deputy);
  // THEN liveliness_lost at once, its later writes and its goodbyes go nowhere, and a late
  // joiner gets none of its latched samples
  auto events = sub.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].reason, LeftReason::liveliness_lost);
  m = nav();
  EXPECT_EQ(pub->publish(m), PublishResult::ok);
  EXPECT_FALSE(sub.take());
  pub.reset();
  EXPECT_TRUE(sub.take_peer_events().empty());
  Subscription<v1::GnssEphemeris> late(chief, topic::gnss_ephemeris);
  EXPECT_FALSE(late.take());
}

TEST_F(InprocBus, DomainsAreIsolated) {
  Bus a(options("chief", 8)), b(options("deputy1", 9));
  Subscription<v1::NavState> sub(a, topic::nav_state);
  Publisher<v1::NavState> pub(b, topic::nav_state);
  EXPECT_EQ(pub.matched_readers(), 0u);
  auto m = nav();
  ASSERT_EQ(pub.publish(m), PublishResult::ok);
  EXPECT_FALSE(sub.take());
}

TEST_F(InprocBus, HandlerMayPublishOnTheTopicItReceives) {
  // A service that answers inside its handler: the nested delivery runs on the same thread.
  Bus bus(options("chief"));
  Publisher<v1::NavState> pub(bus, topic::nav_state);
  int handled = 0;
  Subscription<v1::NavState> sub(bus, topic::nav_state, [&](const v1::NavState&, const SampleMeta& meta) {
    ++handled;
    if (meta.seq < 3) {
      auto m = nav();
      EXPECT_EQ(pub.publish(m), PublishResult::ok);
    }
  });
  auto m = nav();
  ASSERT_EQ(pub.publish(m), PublishResult::ok);
  EXPECT_EQ(handled, 3);
}

TEST_F(InprocBus, StampsAreJudgedOnTheStepClock) {
  // The bus's future and age limits follow the step clock, so a clock jump shows in its counters.
  Bus chief(options("chief")), deputy(options("deputy1"));
  Subscription<v1::NavState> sub(chief, topic::nav_state);
  Publisher<v1::NavState> pub(deputy, topic::nav_state);
  auto m = nav();
  m.mutable_header()->set_t_gps_ns(clock.now_gps_ns() + 10'000 * kMs);  // 10 s ahead
  ASSERT_EQ(pub.publish(m), PublishResult::ok);
  clock.advance_by(120'000 * kMs);  // nav/state older than 60 s is too old
  m.mutable_header()->set_t_gps_ns(kStart_ns);
  ASSERT_EQ(pub.publish(m), PublishResult::ok);
  EXPECT_FALSE(sub.take());
  EXPECT_EQ(sub.counters().from_future, 1u);
  EXPECT_EQ(sub.counters().too_old, 1u);
}

}  // namespace
}  // namespace coopnav::bus
