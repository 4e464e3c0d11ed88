// Flight records across processes, on loopback: a live swarm (the paper's two-deputy case,
// every service its own process, Cyclone chief and Fast DDS deputies) recorded by
// `coopnav record`; every topic is in the file with as many messages as the services say they
// published; the reference reader (@mcap/core) reads it; `coopnav estimator --replay` reruns the
// chief's filter on it twice with bit-identical nav/state; `coopnav replay` publishes it again
// for a second recorder. A recorder killed by SIGKILL leaves its complete chunks, and
// `coopnav record --recover` makes the file indexed again; a write error ends it with status 1.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <tuple>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/record/mcap_reader.hpp"
#include "live_swarm.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::LiveSwarm;
using coopnav::testing::ProcessGroup;
namespace record = coopnav::record;

const std::filesystem::path kJs = std::filesystem::path(COOPNAV_SOURCE_DIR) / "tests" / "js";

class McapMultiProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why))
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  }
};

std::string temp(const std::string& name) {
  return ::testing::TempDir() + "/mcap_mp_" + std::to_string(::getpid()) + "_" + name;
}

// The number after `label` (e.g. "done: ") in the first line holding `key`; -1 when absent.
long long count_before(const ChildProcess& p, const std::string& key, const std::string& label) {
  for (const std::string& l : p.lines()) {
    const auto k = l.find(key);
    if (k == std::string::npos) continue;
    // The count is the last integer before `label` in the line.
    const auto at = l.find(label, k);
    if (at == std::string::npos) continue;
    std::size_t end = at;
    while (end > 0 && l[end - 1] == ' ') --end;
    std::size_t begin = end;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(l[begin - 1]))) --begin;
    if (begin == end) continue;
    return std::stoll(l.substr(begin, end - begin));
  }
  return -1;
}

using Counts = std::map<std::pair<std::string, std::string>, long long>;  // (topic, vehicle) -> messages

Counts count_messages(const std::string& path) {
  Counts c;
  const record::ReadResult r =
      record::read_mcap(path, [&](const record::Message&, const record::Channel& ch) {
        ++c[{ch.topic, ch.metadata.at("vehicle")}];
      });
  EXPECT_TRUE(r.complete) << path << ": " << r.truncation;
  return c;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST_F(McapMultiProcess, LiveSwarmRecordedReadAndReplayedBitIdentically) {
  constexpr int kDomain = 191;
  LiveSwarm s(kDomain, 4.0, 60.0, 6.0);  // 60 s of flight at 4x
  const std::string file = temp("swarm.mcap");
  auto& recorder =
      s.group.start({LiveSwarm::kCoopnav, "record", "--out", file, "--domain", std::to_string(kDomain),
                     "--dds", "cyclone", "--scenario", LiveSwarm::kScenario, "--clock", s.clock},
                    "recorder");
  ASSERT_TRUE(recorder.wait_for_line("record: domain", 30s)) << s.group.report();
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief", {"--cdgnss"});
  auto& vision = s.start("vision", "chief");
  auto& estimator = s.start("estimator", "chief");
  auto& deputy1 = s.start("gnss", "deputy1");
  auto& deputy2 = s.start("gnss", "deputy2");
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy1, &deputy2, &estimator})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(60)), 0) << p->name() << "\n" << s.group.report();
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait_exit(30s), 0) << recorder.output();
  ASSERT_TRUE(recorder.wait_for_line("record: wrote", 1s)) << recorder.output();

  // Every topic the swarm publishes is there, with as many messages as were published.
  Counts got = count_messages(file);
  std::map<std::string, long long> per_topic;
  for (const auto& [key, n] : got) per_topic[key.first] += n;
  for (const char* topic :
       {"coopnav/imu", "coopnav/mag", "coopnav/gnss/raw", "coopnav/gnss/fix", "coopnav/cdgnss/baseline",
        "coopnav/vision/los", "coopnav/nav/state", "coopnav/vehicle/status", "coopnav/sim/truth"})
    EXPECT_GT(per_topic[topic], 0) << topic << " is missing\n" << recorder.output();
  const std::tuple<const char*, const char*, ChildProcess*, const char*, const char*> published[] = {
      {"coopnav/imu", "chief", &sensors, "done: ", " imu"},
      {"coopnav/mag", "chief", &sensors, "done: ", " mag"},
      {"coopnav/sim/truth", "chief", &sensors, "done: ", " truth samples published"},
      {"coopnav/gnss/raw", "chief", &gnss, "chief done: ", " raw epochs published"},
      {"coopnav/gnss/fix", "chief", &gnss, "chief done: ", " fixes"},
      {"coopnav/gnss/raw", "deputy1", &deputy1, "deputy1 done: ", " raw epochs published"},
      {"coopnav/gnss/fix", "deputy1", &deputy1, "deputy1 done: ", " fixes"},
      {"coopnav/gnss/raw", "deputy2", &deputy2, "deputy2 done: ", " raw epochs published"},
      {"coopnav/nav/state", "chief", &estimator, "done: ", " nav/state published"},
  };
  for (const auto& [topic, vehicle, process, key, label] : published) {
    const long long n = count_before(*process, key, label);
    EXPECT_GT(n, 0) << topic << " from " << vehicle << ": no count in\n" << process->output();
    const long long recorded = got[std::make_pair(topic, vehicle)];
    std::printf("%s from %s: published %lld, recorded %lld\n", topic, vehicle, n, recorded);
    if (coopnav::bus::find_topic(topic).qos == coopnav::bus::QosClass::sensor_stream) {
      // Best effort (imu, mag, sim/truth): what a loaded machine's socket buffers drop is lost by
      // design; all but 1 % must arrive, and nothing more than was published.
      EXPECT_GE(recorded * 100, n * 99) << topic << " from " << vehicle << "\n" << recorder.output();
      EXPECT_LE(recorded, n) << topic << " from " << vehicle;
    } else {  // reliable: every one
      EXPECT_EQ(recorded, n) << topic << " from " << vehicle << "\n" << recorder.output();
    }
  }

  // The chief's baselines, as the CDGNSS summary counts them per deputy.
  const long long baselines = count_before(gnss, "cdgnss: deputy1:", " baselines published") +
                              count_before(gnss, "cdgnss: deputy2:", " baselines published");
  EXPECT_EQ(got[std::make_pair("coopnav/cdgnss/baseline", "chief")], baselines) << gnss.output();
  for (const auto& [key, n] : got)
    std::printf("recorded %s from %s: %lld\n", key.first.c_str(), key.second.c_str(), n);
  // The reference reader opens, seeks and decodes it.
  if (std::filesystem::exists(kJs / "node_modules" / "@mcap" / "core")) {
    ProcessGroup g;
    auto& node = g.start({"/usr/bin/env", "node", (kJs / "read_mcap.cjs").string(), file}, "node");
    EXPECT_EQ(node.wait_exit(120s), 0) << node.output();
    long long total = 0;
    for (const auto& [key, n] : got) total += n;
    EXPECT_TRUE(node.wait_for_line("\"indexed\":" + std::to_string(total) + ",", 1s)) << node.output();
  } else {
    std::printf("reference reader skipped: %s/node_modules is absent\n", kJs.c_str());
  }

  // The chief's filter on the recording, twice: bit-identical nav/state.
  std::string digest[2];
  for (int run = 0; run < 2; ++run) {
    ProcessGroup g;
    auto& replay =
        g.start({LiveSwarm::kCoopnav, "estimator", "--vehicle", "chief", "--scenario", LiveSwarm::kScenario,
                 "--replay", file, "--replay-out", temp("replay" + std::to_string(run) + ".mcap")},
                "estimator --replay");
    EXPECT_EQ(replay.wait_exit(300s), 0) << replay.output();
    const auto line = replay.wait_for_line("nav/state out", 1s);
    ASSERT_TRUE(line) << replay.output();
    digest[run] = line->substr(line->find("digest"));
    EXPECT_GT(count_before(replay, "replay:", " nav/state out"),
              got[std::make_pair("coopnav/nav/state", "chief")] / 2)
        << *line;
  }
  std::printf("replays: %s / %s\n", digest[0].c_str(), digest[1].c_str());
  EXPECT_EQ(digest[0], digest[1]);
  const std::string a = slurp(temp("replay0.mcap")), b = slurp(temp("replay1.mcap"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "the two replays' nav/state files differ";
}

TEST_F(McapMultiProcess, ReplayPublishesTheRecordingForAnotherRecorder) {
  constexpr int kDomain = 192;
  LiveSwarm s(kDomain, 4.0, 12.0, 5.0);
  const std::string first = temp("first.mcap"), second = temp("second.mcap");
  auto& rec1 = s.group.start(
      {LiveSwarm::kCoopnav, "record", "--out", first, "--domain", std::to_string(kDomain), "--topics",
       "gnss/raw,gnss/fix,sim/truth", "--scenario", LiveSwarm::kScenario, "--clock", s.clock},
      "recorder");
  ASSERT_TRUE(rec1.wait_for_line("record: domain", 30s)) << s.group.report();
  auto& sensors = s.start("sensors", "chief");
  auto& deputy1 = s.start("gnss", "deputy1");
  for (ChildProcess* p : {&sensors, &deputy1})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(40)), 0) << s.group.report();
  rec1.signal(SIGINT);
  ASSERT_EQ(rec1.wait_exit(30s), 0) << rec1.output();
  const Counts recorded = count_messages(first);
  ASSERT_GT(recorded.size(), 1u);

  // Replayed at 4x onto another domain; the second recorder runs on the clock replay prints.
  ProcessGroup g;
  auto& replay = g.start({LiveSwarm::kCoopnav, "replay", first, "--rate", "4", "--domain", "193", "--dds",
                          "fastdds", "--lead", "6"},
                         "replay");
  const auto started = replay.wait_for_line("clock sim:", 30s);
  ASSERT_TRUE(started) << replay.output();
  const std::string clock = started->substr(started->find("clock ") + 6);
  auto& rec2 = g.start({LiveSwarm::kCoopnav, "record", "--out", second, "--domain", "193", "--clock", clock},
                       "recorder 2");
  ASSERT_TRUE(rec2.wait_for_line("record: domain", 30s)) << g.report();
  EXPECT_EQ(replay.wait_exit(120s), 0) << replay.output();
  // The last reliable samples reach the second recorder before it stops.
  rec2.signal(SIGINT);
  ASSERT_EQ(rec2.wait_exit(30s), 0) << rec2.output();
  const Counts again = count_messages(second);
  for (const auto& [key, n] : recorded) {
    if (key.first == "coopnav/sim/truth") {  // best effort: most, not all, is promised
      EXPECT_GE(again.count(key) ? again.at(key) : 0, n * 9 / 10) << key.first << " from " << key.second;
    } else {
      EXPECT_EQ(again.count(key) ? again.at(key) : 0, n) << key.first << " from " << key.second << "\n"
                                                         << g.report();
    }
  }
}

TEST_F(McapMultiProcess, KilledRecorderLeavesCompleteChunksAndRecovers) {
  constexpr int kDomain = 194;
  LiveSwarm s(kDomain, 4.0, 60.0, 3.0);
  const std::string file = temp("killed.mcap");
  auto& recorder =
      s.group.start({LiveSwarm::kCoopnav, "record", "--out", file, "--domain", std::to_string(kDomain),
                     "--chunk-interval", "0.2", "--scenario", LiveSwarm::kScenario, "--clock", s.clock},
                    "recorder");
  ASSERT_TRUE(recorder.wait_for_line("record: domain", 30s)) << s.group.report();
  s.start("sensors", "chief");
  // Waits until the file holds at least 5 complete chunks.
  std::size_t chunks = 0;
  for (auto deadline = std::chrono::steady_clock::now() + 60s;
       chunks < 5 && std::chrono::steady_clock::now() < deadline;) {
    std::this_thread::sleep_for(100ms);
    try {
      chunks = record::read_mcap(file).chunks.size();
    } catch (const record::McapError&) {
    }
  }
  ASSERT_GE(chunks, 5u) << s.group.report();
  recorder.signal(SIGKILL);
  ASSERT_EQ(recorder.wait_exit(10s), 128 + SIGKILL);

  std::size_t streamed = 0;
  const record::ReadResult cut =
      record::read_mcap(file, [&](const record::Message&, const record::Channel&) { ++streamed; });
  EXPECT_FALSE(cut.complete);
  EXPECT_TRUE(cut.truncated);
  EXPECT_GE(cut.chunks.size(), 5u);
  EXPECT_THROW(record::read_summary(file), record::McapError);
  if (std::filesystem::exists(kJs / "node_modules" / "@mcap" / "core")) {
    ProcessGroup g;
    auto& node = g.start({"/usr/bin/env", "node", (kJs / "read_mcap.cjs").string(), file, "--cut"}, "node");
    EXPECT_EQ(node.wait_exit(60s), 0) << node.output();
    EXPECT_TRUE(node.wait_for_line("\"stream\":" + std::to_string(streamed) + ",", 1s)) << node.output();
  }
  ProcessGroup g;
  auto& recover = g.start({LiveSwarm::kCoopnav, "record", "--recover", file}, "recover");
  EXPECT_EQ(recover.wait_exit(60s), 0) << recover.output();
  EXPECT_TRUE(recover.wait_for_line("recovered " + std::to_string(streamed) + " messages", 1s))
      << recover.output();
  EXPECT_EQ(record::read_summary(file).statistics.message_count, streamed);
}

TEST_F(McapMultiProcess, WriteErrorEndsTheRecorderWithTheReason) {
  ProcessGroup g;
  auto& recorder =
      g.start({LiveSwarm::kCoopnav, "record", "--out", "/dev/full", "--domain", "195"}, "recorder");
  EXPECT_EQ(recorder.wait_exit(30s), 1) << recorder.output();
  EXPECT_NE(recorder.output().find("/dev/full: write failed: No space left on device"), std::string::npos)
      << recorder.output();
}

}  // namespace
