// Every message type through each backend, in one process (two participants),
// with every field compared; publisher refusals; peers and counters.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <vector>

#include "bus_test_util.hpp"
#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "support/sample_messages.hpp"
#include "support/typed_topics.hpp"

namespace coopnav::bus {
namespace {

using namespace std::chrono_literals;

class RoundTrip : public ::testing::TestWithParam<Vendor> {
 protected:
  int domain(int base) const { return base + (GetParam() == Vendor::cyclone ? 0 : 1); }
  BusOptions options(const std::string& vehicle, int dom) const {
    BusOptions o;
    o.vendor = GetParam();
    o.domain = dom;
    o.vehicle = vehicle;
    return o;
  }
};

TEST_P(RoundTrip, EveryMessageTypeArrivesIntact) {
  Bus writer_bus(options("deputy1", domain(110)));
  Bus reader_bus(options("chief", domain(110)));
  for (const TopicSpec& spec : topic_table()) {
    testing::visit_topic(spec.name, [&]<class Msg>() {
      Subscription<Msg> sub(reader_bus, spec.name);
      Publisher<Msg> pub(writer_bus, spec.name);
      ASSERT_TRUE(
          testing::eventually([&] { return pub.matched_readers() > 0 && sub.matched_writers() > 0; }, 10s))
          << spec.name;
      auto sample = testing::sample_for_topic(spec.name, 42, writer_bus.now_gps_ns());
      Msg& sent = static_cast<Msg&>(*sample);
      std::optional<Received<Msg>> got;
      // Best-effort streams may lose a sample right after matching: send until one arrives.
      for (int attempt = 0; attempt < 20 && !got; ++attempt) {
        ASSERT_EQ(pub.publish(sent, "subject-1"), PublishResult::ok);
        if (sub.wait(200ms)) got = sub.take();
      }
      ASSERT_TRUE(got) << spec.name;
      EXPECT_EQ(got->vehicle, "deputy1");
      EXPECT_EQ(got->subject, "subject-1");
      EXPECT_EQ(got->stamp_ns, sent.header().t_gps_ns());
      EXPECT_EQ(got->message.header().message_type(), spec.message_type);
      EXPECT_EQ(got->message.header().vehicle(), "deputy1");
      // The received message is the one sent except for the sequence number of later attempts.
      Msg expected = sent;
      expected.mutable_header()->set_seq(got->seq);
      EXPECT_EQ(testing::difference(expected, got->message), "") << spec.name;
      const TopicCounters c = sub.counters();
      EXPECT_GE(c.accepted, 1u);
      EXPECT_EQ(c.dropped(), 0u) << spec.name;
      EXPECT_EQ(sub.peers(), std::vector<std::string>{"deputy1"});
    });
  }
  for (const TopicCounters& c : writer_bus.counters()) EXPECT_GE(c.published, 1u) << c.topic;
  for (const TopicCounters& c : reader_bus.counters()) EXPECT_GE(c.peers_joined, 1u) << c.topic;
}

// A subscription of the publishing Bus itself: the vendors may hand it the sample
// inside the write, where the bus uses the message being written instead of
// decoding the bytes; queued and handler deliveries both carry every field.
TEST_P(RoundTrip, OwnBusSubscriptionGetsItsMessagesIntact) {
  Bus bus(options("deputy1", domain(118)));
  std::mutex mutex;
  std::vector<v1::NavState> handled;
  Subscription<v1::NavState> queued(bus, topic::nav_state);
  Subscription<v1::NavState> with_handler(bus, topic::nav_state,
                                          [&](const v1::NavState& m, const SampleMeta& meta) {
                                            std::lock_guard lock(mutex);
                                            EXPECT_EQ(meta.vehicle, "deputy1");
                                            handled.push_back(m);
                                          });
  Publisher<v1::NavState> pub(bus, topic::nav_state);
  ASSERT_TRUE(testing::eventually([&] { return pub.matched_readers() >= 2; }, 10s));
  auto sample = testing::sample_for_topic(topic::nav_state, 7, bus.now_gps_ns());
  auto& sent = static_cast<v1::NavState&>(*sample);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(pub.publish(sent), PublishResult::ok);
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard lock(mutex);
        return handled.size() == 3;
      },
      10s));
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    ASSERT_TRUE(queued.wait(2s));
    auto got = queued.take();
    ASSERT_TRUE(got);
    EXPECT_EQ(got->seq, seq);
    v1::NavState expected = sent;
    expected.mutable_header()->set_seq(seq);
    EXPECT_EQ(testing::difference(expected, got->message), "");
    std::lock_guard lock(mutex);
    EXPECT_EQ(testing::difference(expected, handled[seq - 1]), "");
  }
  EXPECT_EQ(queued.counters().accepted, 3u);
  EXPECT_EQ(with_handler.counters().accepted, 3u);
  EXPECT_EQ(queued.counters().dropped(), 0u);
  EXPECT_EQ(queued.peers(), std::vector<std::string>{"deputy1"});
}

TEST_P(RoundTrip, PublisherRefusesMissingStampAndOversizedMessages) {
  Bus bus(options("deputy1", domain(112)));
  Publisher<v1::ImuSample> imu(bus, topic::imu);
  v1::ImuSample sample;
  EXPECT_EQ(imu.publish(sample), PublishResult::missing_stamp);
  sample.mutable_header()->set_t_gps_ns(bus.now_gps_ns());
  sample.mutable_header()->set_source(std::string(2000, 'x'));  // beyond imu's 1 KiB
  EXPECT_EQ(imu.publish(sample), PublishResult::oversized);
  sample.mutable_header()->set_source("imu0");
  EXPECT_EQ(imu.publish(sample), PublishResult::ok);
  const TopicCounters c = bus.counters()[topic_index(topic::imu)];
  EXPECT_EQ(c.publish_failed, 2u);
  EXPECT_EQ(c.published, 1u);
}

TEST_P(RoundTrip, WrongMessageTypeForTopicIsRejectedAtConstruction) {
  Bus bus(options("deputy1", domain(114)));
  EXPECT_THROW((Publisher<v1::ImuSample>(bus, topic::nav_state)), std::invalid_argument);
  EXPECT_THROW((Subscription<v1::NavState>(bus, topic::imu)), std::invalid_argument);
  EXPECT_THROW((Publisher<v1::ImuSample>(bus, "coopnav/bogus")), std::invalid_argument);
}

TEST_P(RoundTrip, CleanShutdownIsReportedAtOnceAndStoppedDataTimesOut) {
  Bus reader_bus(options("chief", domain(116)));
  Subscription<v1::NavState> sub(reader_bus, topic::nav_state);
  {
    Bus writer_bus(options("deputy1", domain(116)));
    Publisher<v1::NavState> pub(writer_bus, topic::nav_state);
    ASSERT_TRUE(testing::eventually([&] { return pub.matched_readers() > 0; }, 10s));
    v1::NavState s;
    s.mutable_header()->set_t_gps_ns(writer_bus.now_gps_ns());
    ASSERT_EQ(pub.publish(s), PublishResult::ok);
    ASSERT_TRUE(sub.wait_peer_event(5s));
    auto events = sub.take_peer_events();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].change, PeerChange::joined);
    EXPECT_EQ(events[0].vehicle, "deputy1");
    EXPECT_EQ(events[0].topic, topic::nav_state);
    // Writer alive (liveliness asserted by the bus) but silent: data_timeout after the deadline.
    // The in-process backend has no thread of its own: deadlines are checked when asked.
    const auto deadline_wait = find_topic(topic::nav_state).deadline_ns * 2 / 1'000'000 * 1ms;
    if (GetParam() == Vendor::inproc) {
      ASSERT_TRUE(testing::eventually(
          [&] {
            inproc::check_deadlines(domain(116));
            return sub.wait_peer_event(1ms);
          },
          deadline_wait));
    } else {
      ASSERT_TRUE(sub.wait_peer_event(deadline_wait));
    }
    events = sub.take_peer_events();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].change, PeerChange::left);
    EXPECT_EQ(events[0].reason, LeftReason::data_timeout);
    // Data again: joined again.
    s.mutable_header()->set_t_gps_ns(writer_bus.now_gps_ns());
    ASSERT_EQ(pub.publish(s), PublishResult::ok);
    ASSERT_TRUE(sub.wait_peer_event(5s));
    events = sub.take_peer_events();
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].change, PeerChange::joined);
  }
  const auto closed = std::chrono::steady_clock::now();
  ASSERT_TRUE(sub.wait_peer_event(1s));
  const auto noticed = std::chrono::steady_clock::now();
  auto events = sub.take_peer_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].change, PeerChange::left);
  EXPECT_EQ(events[0].reason, LeftReason::writer_gone);
  std::printf("clean shutdown noticed after %.1f ms\n",
              std::chrono::duration<double, std::milli>(noticed - closed).count());
  EXPECT_TRUE(sub.peers().empty());
}

INSTANTIATE_TEST_SUITE_P(Vendors, RoundTrip,
                         ::testing::Values(Vendor::cyclone, Vendor::fastdds, Vendor::inproc),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace coopnav::bus
