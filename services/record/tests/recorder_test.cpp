// The recorder and the player on the in-process bus with a step clock: GIVEN vehicles
// publishing every topic, WHEN the recorder writes them, THEN the file holds each message with
// its channel (topic, vehicle, subject), log time (the recorder's clock at arrival), publish
// time (the header's stamp) and a schema that decodes it; WHEN the player publishes the file
// again, THEN a subscriber receives the same messages from the same vehicles.
#include "coopnav/services/record/recorder.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/services/record/mcap_reader.hpp"
#include "coopnav/services/record/player.hpp"
#include "coopnav/v1/gnss_fix.pb.h"
#include "sample_recording.hpp"

namespace coopnav::record {
namespace {

namespace pb = google::protobuf;
using testing::inproc;
using testing::kStart;
using testing::publish_rounds;
using testing::Sent;

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/mcap_" + std::to_string(::getpid()) + "_" + name + ".mcap";
}

TEST(McapRecorder, GivenFixesAndBaselinesWhenRecordedThenLocationFixAndFrameTransformAreBesideThem) {
  bus::StepClock clock(kStart);
  const std::string path = temp_path("standard");
  std::vector<Sent> sent;
  {
    bus::Bus rec_bus(inproc(42, "recorder", clock));
    McapWriter writer(path);
    RecorderOptions options;
    options.topics = {"coopnav/gnss/fix", "coopnav/cdgnss/baseline"};
    Recorder recorder(rec_bus, writer, options);
    sent = publish_rounds(42, clock, 6);
    recorder.poll();
    EXPECT_GT(recorder.standard_written(), 0u);
    writer.close();
  }
  std::map<std::string, std::vector<std::pair<Message, Channel>>> by_topic;
  const ReadResult r =
      read_mcap(path, [&](const Message& m, const Channel& c) { by_topic[c.topic].emplace_back(m, c); });
  ASSERT_TRUE(r.complete);
  std::map<std::uint16_t, std::string> schema_name;
  for (const auto& [id, schema] : r.schemas) schema_name[id] = schema.name;
  std::map<std::string, std::size_t> fixes;  // with a solution, per vehicle
  std::size_t baselines = 0;
  for (const Sent& s : sent) {
    v1::GnssFix f;
    if (s.topic == "coopnav/gnss/fix" && f.ParseFromString(s.bytes) && f.status() != v1::FIX_STATUS_NONE)
      ++fixes[s.vehicle];
    baselines += s.topic == "coopnav/cdgnss/baseline";
  }
  // Every fix with a solution: a LocationFix on its vehicle's topic.
  for (const char* vehicle : {"chief", "deputy1"}) {
    const auto& got = by_topic["coopnav/location/" + std::string(vehicle)];
    EXPECT_GT(fixes[vehicle], 0u);
    EXPECT_EQ(got.size(), fixes[vehicle]) << vehicle;
    for (const auto& [m, c] : got) {
      EXPECT_EQ(schema_name[c.schema_id], "foxglove.LocationFix");
      EXPECT_EQ(c.metadata.at(kVehicleKey), vehicle);
    }
  }
  EXPECT_EQ(by_topic["coopnav/tf"].size(), baselines);
  for (const auto& [m, c] : by_topic["coopnav/tf"])
    EXPECT_EQ(schema_name[c.schema_id], "foxglove.FrameTransform");
  // The standard schemas decode by themselves too (checked with the others below).
  for (const auto& [id, schema] : r.schemas) {
    pb::FileDescriptorSet set;
    ASSERT_TRUE(set.ParseFromString(schema.data));
    pb::DescriptorPool pool;
    for (const auto& f : set.file()) ASSERT_NE(pool.BuildFile(f), nullptr) << schema.name;
    EXPECT_NE(pool.FindMessageTypeByName(schema.name), nullptr) << schema.name;
  }
}

TEST(McapRecorder, GivenEveryTopicWhenRecordedThenEachMessageIsInItsChannelWithItsTimes) {
  bus::StepClock clock(kStart);
  const std::string path = temp_path("recorder");
  std::vector<Sent> sent;
  {
    bus::Bus rec_bus(inproc(41, "recorder", clock));
    McapWriter writer(path);
    RecorderOptions options;
    options.standard_messages = false;  // the standard messages: the test above
    Recorder recorder(rec_bus, writer, options);
    sent = publish_rounds(41, clock, 20);
    EXPECT_EQ(recorder.poll(), sent.size());
    for (const auto& [topic, n] : recorder.written()) EXPECT_EQ(n, 40u) << topic;
    EXPECT_EQ(recorder.written().size(), bus::topic_table().size());
    writer.close();
  }
  std::vector<std::pair<Message, Channel>> got;
  const ReadResult r = read_mcap(path, [&](const Message& m, const Channel& c) { got.emplace_back(m, c); });
  ASSERT_TRUE(r.complete);
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const auto& [m, c] = got[i];
    EXPECT_EQ(c.topic, sent[i].topic);
    EXPECT_EQ(c.metadata.at(kVehicleKey), sent[i].vehicle);
    EXPECT_EQ(c.metadata.at(kSubjectKey), sent[i].subject);
    EXPECT_EQ(c.message_encoding, "protobuf");
    EXPECT_EQ(m.log_time_ns, static_cast<std::uint64_t>(sent[i].log_ns));
    EXPECT_EQ(m.publish_time_ns, static_cast<std::uint64_t>(sent[i].stamp_ns));
    EXPECT_EQ(m.data, sent[i].bytes) << c.topic;
  }
  // One schema per topic, one channel per (topic, vehicle, subject).
  EXPECT_EQ(r.schemas.size(), bus::topic_table().size());
  std::size_t keyed = 0;
  for (const bus::TopicSpec& s : bus::topic_table()) keyed += s.subject.empty() ? 2 : 4;
  EXPECT_EQ(r.channels.size(), keyed);

  // Each schema decodes its messages by itself: a pool built from the file's descriptor set.
  std::map<std::uint16_t, std::unique_ptr<pb::DescriptorPool>> pools;
  pb::DynamicMessageFactory factory;
  for (const auto& [id, schema] : r.schemas) {
    EXPECT_EQ(schema.encoding, "protobuf");
    pb::FileDescriptorSet set;
    ASSERT_TRUE(set.ParseFromString(schema.data));
    EXPECT_GE(set.file_size(), 2) << schema.name << ": its imports are in the set";
    auto pool = std::make_unique<pb::DescriptorPool>();
    for (const auto& f : set.file()) ASSERT_NE(pool->BuildFile(f), nullptr) << f.name();
    ASSERT_NE(pool->FindMessageTypeByName(schema.name), nullptr) << schema.name;
    pools[id] = std::move(pool);
  }
  for (const auto& [m, c] : got) {
    const pb::Descriptor* d = pools.at(c.schema_id)->FindMessageTypeByName(r.schemas.at(c.schema_id).name);
    std::unique_ptr<pb::Message> dyn(factory.GetPrototype(d)->New());
    ASSERT_TRUE(dyn->ParseFromString(m.data));
    EXPECT_EQ(dyn->SerializeAsString(), m.data) << c.topic;
    const pb::Message& header = dyn->GetReflection()->GetMessage(*dyn, d->FindFieldByName("header"));
    const pb::FieldDescriptor* t = header.GetDescriptor()->FindFieldByName("t_gps_ns");
    EXPECT_EQ(static_cast<std::uint64_t>(header.GetReflection()->GetInt64(header, t)), m.publish_time_ns);
  }
}

TEST(McapRecorder, GivenWrittenMessagesWhenFlushedThenEachHasARecordToDiskLatency) {
  bus::StepClock clock(kStart);
  const std::string path = temp_path("latency");
  bus::Bus rec_bus(inproc(42, "recorder", clock));
  McapWriter writer(path);
  Recorder recorder(rec_bus, writer);
  const std::vector<Sent> sent = publish_rounds(42, clock, 3);
  // GIVEN messages written but not flushed: none counted yet
  ASSERT_EQ(recorder.poll(), sent.size());
  EXPECT_EQ(recorder.disk_latency().messages, 0u);
  // WHEN flushed, THEN each is counted once, percentiles ordered and bounded by the maximum
  recorder.flush();
  const DiskLatency d = recorder.disk_latency();
  EXPECT_EQ(d.messages, sent.size());
  EXPECT_GE(d.p50_ms, 0.0);
  EXPECT_LE(d.p50_ms, d.p99_ms);
  EXPECT_LE(d.p99_ms, d.max_ms);
  // AND a second flush with nothing new counts nothing twice
  recorder.flush();
  EXPECT_EQ(recorder.disk_latency().messages, sent.size());
  writer.close();
  std::remove(path.c_str());
}

TEST(McapRecorder, GivenARecordingWhenPlayedThenTheSameMessagesArriveFromTheSameVehicles) {
  bus::StepClock clock(kStart);
  const std::string path = temp_path("player");
  {
    bus::Bus rec_bus(inproc(42, "recorder", clock));
    McapWriter writer(path);
    Recorder recorder(rec_bus, writer, {{"coopnav/cdgnss/baseline", "coopnav/nav/state"}});
    publish_rounds(42, clock, 10);
    recorder.poll();
  }  // the writer closes the file
  const Recording rec = load_recording(path);
  ASSERT_EQ(rec.messages.size(), 40u);
  EXPECT_FALSE(rec.truncated);
  EXPECT_EQ(load_recording(path, {"coopnav/nav/state"}).messages.size(), 20u);
  EXPECT_THROW(load_recording(path, {"coopnav/nope"}), std::invalid_argument);

  bus::StepClock replay_clock(rec.messages.front().log_ns);
  bus::Bus listener(inproc(43, "listener", replay_clock));
  bus::Subscription<v1::CdgnssBaseline> baselines(listener, bus::topic::cdgnss_baseline);
  bus::Subscription<v1::NavState> navs(listener, bus::topic::nav_state);
  Player player(
      [&](const std::string& v) { return std::make_unique<bus::Bus>(inproc(43, v, replay_clock)); });
  for (const RecordedMessage& m : rec.messages) {
    replay_clock.set(m.log_ns);
    EXPECT_TRUE(player.publish(m));
  }
  EXPECT_EQ(player.published(), 40u);
  EXPECT_EQ(player.buses().size(), 2u);
  std::size_t i = 0;
  std::map<std::string, int> from;
  while (auto b = baselines.take()) {
    ++from[b->vehicle];
    EXPECT_EQ(b->subject, (i++ / 2) % 2 ? "G05" : "G07");
    EXPECT_EQ(b->message.header().vehicle(), b->vehicle);
  }
  while (auto n = navs.take()) ++from[n->vehicle];
  EXPECT_EQ(from["chief"], 20);
  EXPECT_EQ(from["deputy1"], 20);

  // A payload that is not the topic's message is counted, not published.
  RecordedMessage bad = rec.messages.front();
  bad.data = std::string("\xff\xff\xff", 3);
  EXPECT_FALSE(player.publish(bad));
  EXPECT_EQ(player.refused().at("replay.decode_failed"), 1u);
}

}  // namespace
}  // namespace coopnav::record
