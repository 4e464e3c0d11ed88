#include "coopnav/bus/topics.hpp"

#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "coopnav/bus/subscription.hpp"
#include "support/sample_messages.hpp"
#include "support/typed_topics.hpp"

namespace coopnav::bus {
namespace {

TEST(Topics, TableNamesAreUniqueAndTypesExist) {
  std::set<std::string> names;
  for (const TopicSpec& spec : topic_table()) {
    EXPECT_TRUE(names.insert(std::string(spec.name)).second) << spec.name;
    EXPECT_EQ(spec.name.rfind("coopnav/", 0), 0u) << spec.name;
    testing::visit_topic(spec.name, [&]<class Msg>() {
      EXPECT_EQ(Msg::descriptor()->full_name(), spec.message_type);
      // Every message carries the common header as field 1.
      const auto* header = Msg::descriptor()->FindFieldByNumber(1);
      ASSERT_NE(header, nullptr);
      EXPECT_EQ(header->message_type()->full_name(), "coopnav.v1.Header");
    });
    EXPECT_GT(spec.history_depth, 0);
    EXPECT_GT(spec.max_payload_bytes, 0u);
    if (spec.qos == QosClass::latched) {
      EXPECT_EQ(spec.history_depth, 1);
    }
    // A killed writer must be reported as liveliness_lost before its data times out.
    if (spec.deadline_ns > 0) {
      EXPECT_GT(spec.deadline_ns, kLivelinessLeaseNs) << spec.name;
    }
  }
  EXPECT_EQ(names.size(), 10u);
}

TEST(Topics, UnknownTopicIsAClearError) {
  try {
    (void)find_topic("coopnav/bogus");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coopnav/bogus"), std::string::npos);
  }
}

TEST(Topics, SampleMessagesFillEveryField) {
  for (const TopicSpec& spec : topic_table()) {
    auto m = testing::sample_for_topic(spec.name, 7, 1'000);
    const auto* d = m->GetDescriptor();
    const auto* r = m->GetReflection();
    for (int i = 0; i < d->field_count(); ++i) {
      const auto* f = d->field(i);
      if (f->containing_oneof() && f != f->containing_oneof()->field(0)) continue;
      EXPECT_TRUE(f->is_repeated() ? r->FieldSize(*m, f) > 0
                                   : r->HasField(*m, f) || f->cpp_type() != f->CPPTYPE_MESSAGE)
          << spec.name << "." << f->name();
    }
    auto same = testing::sample_for_topic(spec.name, 7, 1'000);
    EXPECT_EQ(testing::difference(*m, *same), "");
    auto other = testing::sample_for_topic(spec.name, 8, 1'000);
    EXPECT_NE(testing::difference(*m, *other), "");
  }
}

TEST(Topics, HeaderCheckNamesEachInconsistency) {
  v1::Header h;
  h.set_schema(v1::SCHEMA_VERSION_1);
  h.set_vehicle("d1");
  h.set_seq(5);
  h.set_t_gps_ns(100);
  h.set_message_type("coopnav.v1.ImuSample");
  const SampleMeta meta{"d1", "", 5, 100};
  using detail::DecodeResult;
  EXPECT_EQ(detail::check_header(h, meta, "coopnav.v1.ImuSample"), DecodeResult::accepted);
  EXPECT_EQ(detail::check_header(h, meta, "coopnav.v1.NavState"), DecodeResult::wrong_type);
  EXPECT_EQ(detail::check_header(h, SampleMeta{"d2", "", 5, 100}, "coopnav.v1.ImuSample"),
            DecodeResult::inconsistent_envelope);
  EXPECT_EQ(detail::check_header(h, SampleMeta{"d1", "", 6, 100}, "coopnav.v1.ImuSample"),
            DecodeResult::inconsistent_envelope);
  EXPECT_EQ(detail::check_header(h, SampleMeta{"d1", "", 5, 101}, "coopnav.v1.ImuSample"),
            DecodeResult::inconsistent_envelope);
  h.set_schema(v1::SCHEMA_VERSION_UNSPECIFIED);
  EXPECT_EQ(detail::check_header(h, meta, "coopnav.v1.ImuSample"), DecodeResult::unsupported_schema);
}

}  // namespace
}  // namespace coopnav::bus

#include "coopnav/bus/status_counters.hpp"

namespace coopnav::bus {
namespace {

TEST(StatusCounters, EveryCounterTravelsInVehicleStatus) {
  TopicCounters c;
  c.topic = "coopnav/imu";
  c.published = 1, c.publish_failed = 2, c.accepted = 3, c.unparsable = 4, c.wrong_type = 5;
  c.unsupported_schema = 6, c.inconsistent_envelope = 7, c.from_future = 8, c.too_old = 9, c.oversized = 10;
  c.queue_overflow = 11, c.peers_joined = 12, c.peers_left = 13;
  v1::VehicleStatus status;
  status.add_bus_counters()->set_topic("stale entry");
  fill_status_counters({c}, status);
  ASSERT_EQ(status.bus_counters_size(), 1);
  const v1::BusTopicCounters& out = status.bus_counters(0);
  EXPECT_EQ(out.topic(), "coopnav/imu");
  // The fields are numbered in the order of TopicCounters: field k+1 holds k.
  const auto* d = out.GetDescriptor();
  for (int field = 2; field <= 14; ++field) {
    EXPECT_EQ(out.GetReflection()->GetUInt64(out, d->FindFieldByNumber(field)),
              static_cast<std::uint64_t>(field - 1))
        << d->FindFieldByNumber(field)->name();
  }
}

}  // namespace
}  // namespace coopnav::bus
