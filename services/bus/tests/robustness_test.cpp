// Malformed samples from a raw DDS writer of the envelope type are counted per
// reason and dropped; valid samples around them still arrive.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "backend.hpp"
#include "bus_state.hpp"
#include "bus_test_util.hpp"
#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/nav_state.pb.h"

namespace coopnav::bus {
namespace {

using namespace std::chrono_literals;

class Robustness : public ::testing::TestWithParam<std::pair<Vendor, Vendor>> {};

std::string serialize(const google::protobuf::Message& m) { return m.SerializeAsString(); }

TEST_P(Robustness, MalformedPayloadsAreCountedAndDropped) {
  const auto [writer_vendor, reader_vendor] = GetParam();
  const int domain = 120 + 2 * static_cast<int>(writer_vendor) + static_cast<int>(reader_vendor);
  BusOptions ro;
  ro.vendor = reader_vendor;
  ro.domain = domain;
  ro.vehicle = "chief";
  Bus reader_bus(ro);
  Subscription<v1::NavState> sub(reader_bus, topic::nav_state);

  BusOptions wo = ro;
  wo.vendor = writer_vendor;
  wo.vehicle = "raw";
  Bus raw_bus(wo);
  // A raw envelope writer, below the typed API: it sends whatever bytes it is given.
  auto raw = raw_bus.state()->participant->create_writer(find_topic(topic::nav_state));
  ASSERT_TRUE(
      testing::eventually([&] { return raw->matched_readers() > 0 && sub.matched_writers() > 0; }, 10s));

  const std::int64_t now = reader_bus.now_gps_ns();
  std::uint64_t seq = 0;
  auto send = [&](const std::string& vehicle, std::int64_t stamp, const std::string& bytes) {
    ++seq;
    ASSERT_TRUE(raw->write(vehicle, "", seq, stamp, reinterpret_cast<const std::uint8_t*>(bytes.data()),
                           bytes.size()));
  };
  auto nav = [&](std::int64_t stamp, const std::string& vehicle) {
    v1::NavState s;
    s.mutable_header()->set_schema(v1::SCHEMA_VERSION_1);
    s.mutable_header()->set_vehicle(vehicle);
    s.mutable_header()->set_seq(seq + 1);
    s.mutable_header()->set_t_gps_ns(stamp);
    s.mutable_header()->set_message_type("coopnav.v1.NavState");
    s.set_cooperation_enabled(true);
    return s;
  };

  send("raw", now, serialize(nav(now, "raw")));                   // valid
  send("raw", now, std::string("\xff\xff\xff\xff garbage", 13));  // unparsable
  send("raw", now, std::string("\x0a\x80\x01", 3));               // truncated length-delimited field
  {
    v1::ImuSample imu;
    imu.mutable_header()->CopyFrom(nav(now, "raw").header());
    imu.mutable_header()->set_message_type("coopnav.v1.ImuSample");
    send("raw", now, serialize(imu));  // wrong_type
  }
  {
    v1::NavState s = nav(now, "raw");
    s.mutable_header()->set_schema(v1::SCHEMA_VERSION_UNSPECIFIED);
    send("raw", now, serialize(s));  // unsupported_schema
  }
  send("raw", now, serialize(nav(now, "someone-else")));  // inconsistent_envelope (vehicle)
  send("raw", now + 3'600'000'000'000LL, serialize(nav(now + 3'600'000'000'000LL, "raw")));  // from_future
  send("raw", now - 3'600'000'000'000LL, serialize(nav(now - 3'600'000'000'000LL, "raw")));  // too_old
  send("raw", now, std::string(find_topic(topic::nav_state).max_payload_bytes + 1, '\0'));   // oversized
  send("raw", now, std::string());               // empty: parses, wrong_type
  send("raw", now, serialize(nav(now, "raw")));  // valid

  ASSERT_TRUE(
      testing::eventually([&] { return sub.counters().accepted + sub.counters().dropped() >= 11; }, 10s))
      << "accepted " << sub.counters().accepted << " dropped " << sub.counters().dropped();
  const TopicCounters c = sub.counters();
  EXPECT_EQ(c.accepted, 2u);
  EXPECT_EQ(c.unparsable, 2u);
  EXPECT_EQ(c.wrong_type, 2u);
  EXPECT_EQ(c.unsupported_schema, 1u);
  EXPECT_EQ(c.inconsistent_envelope, 1u);
  EXPECT_EQ(c.from_future, 1u);
  EXPECT_EQ(c.too_old, 1u);
  EXPECT_EQ(c.oversized, 1u);
  int delivered = 0;
  while (auto r = sub.take()) {
    EXPECT_TRUE(r->message.cooperation_enabled());
    ++delivered;
  }
  EXPECT_EQ(delivered, 2);
  // The bus-wide counters include this subscription's.
  const TopicCounters total = reader_bus.counters()[topic_index(topic::nav_state)];
  EXPECT_EQ(total.dropped(), c.dropped());
}

INSTANTIATE_TEST_SUITE_P(Pairings, Robustness,
                         ::testing::Values(std::pair{Vendor::cyclone, Vendor::cyclone},
                                           std::pair{Vendor::fastdds, Vendor::fastdds},
                                           std::pair{Vendor::fastdds, Vendor::cyclone},
                                           std::pair{Vendor::cyclone, Vendor::fastdds}),
                         [](const auto& info) {
                           return std::string(to_string(info.param.first)) + "_to_" +
                                  std::string(to_string(info.param.second));
                         });

}  // namespace
}  // namespace coopnav::bus
