// The bus across processes: every message type per backend, Fast DDS <-> Cyclone
// interop for every QoS class (with a transient-local late joiner), leave
// detection after SIGKILL and clean shutdown, twenty participants discovering each
// other. Each test case runs in its own network namespace when root (ctest starts
// one process per case), and on its own domain id in any case.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "coopnav/bus/topics.hpp"
#include "coopnav/bus/vendor.hpp"
#include "coopnav/testing/processes.hpp"

namespace coopnav::bus {
namespace {

using namespace std::chrono_literals;
using coopnav::testing::ProcessGroup;

const std::string kProbe = COOPNAV_BUS_PROBE;

class MultiProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why)) {
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
    }
  }
};

std::vector<std::string> probe(const std::string& mode, Vendor v, int domain, const std::string& vehicle,
                               std::string_view topic, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{
      kProbe,      mode,    "--dds",   std::string(to_string(v)), "--domain", std::to_string(domain),
      "--vehicle", vehicle, "--topic", std::string(topic)};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

// Writer process -> reader process on one topic: `count` messages, each compared field by field.
// A best-effort stream may lose samples (its first ones while discovery completes on the
// reader's side: Fast DDS matches the writer's side first), so there the writer streams
// until the reader has `count` samples, which must arrive intact and in order; reliable
// topics must deliver exactly the `count` that were written.
void expect_transfer(Vendor writer, Vendor reader, int domain, std::string_view topic, int count,
                     const std::string& writer_config = {}, const std::string& reader_config = {}) {
  const bool best_effort = find_topic(topic).qos == QosClass::sensor_stream;
  ProcessGroup group;
  auto& sub = group.start(
      probe("sub", reader, domain, "chief", topic,
            {"--expect", std::to_string(count), "--timeout-ms", "15000", "--dds-config", reader_config}),
      "sub");
  ASSERT_TRUE(sub.wait_for_line("READY", 10s)) << group.report();
  auto& pub = group.start(
      probe("pub", writer, domain, "deputy1", topic,
            {"--count", best_effort ? "-1" : std::to_string(count), "--period-ms", "20", "--wait-readers",
             "1", "--linger-ms", best_effort ? "-1" : "500", "--dds-config", writer_config}),
      "pub");
  ASSERT_TRUE(sub.wait_for_line("DONE", 20s)) << group.report();
  EXPECT_EQ(sub.wait_exit(5s), 0) << group.report();
  EXPECT_EQ(sub.count_lines(" ok"), static_cast<std::size_t>(count)) << topic << "\n" << group.report();
  EXPECT_EQ(sub.count_lines("mismatch"), 0u) << group.report();
  EXPECT_TRUE(sub.wait_for_line("PEER joined deputy1", 1s)) << group.report();
  if (best_effort) {
    std::uint64_t previous = 0;
    for (const std::string& line : sub.lines()) {
      if (line.rfind("MSG deputy1 ", 0) != 0) continue;
      const std::uint64_t seq = std::stoull(line.substr(std::string("MSG deputy1 ").size()));
      EXPECT_GT(seq, previous) << "out of order\n" << group.report();
      previous = seq;
    }
    pub.signal(SIGTERM);
    EXPECT_EQ(pub.wait_exit(5s), 0) << group.report();
  } else {
    EXPECT_TRUE(pub.wait_for_line("PUBLISHED " + std::to_string(count), 5s)) << group.report();
  }
}

class CrossProcess : public MultiProcess, public ::testing::WithParamInterface<Vendor> {};

TEST_P(CrossProcess, EveryMessageTypeArrivesIntact) {
  const int domain = 140 + static_cast<int>(GetParam());
  for (const TopicSpec& spec : topic_table()) {
    // Latched topics keep one sample per instance: a single message is the exact check.
    expect_transfer(GetParam(), GetParam(), domain, spec.name, spec.qos == QosClass::latched ? 1 : 3);
  }
}

INSTANTIATE_TEST_SUITE_P(Vendors, CrossProcess, ::testing::Values(Vendor::cyclone, Vendor::fastdds),
                         [](const auto& info) { return std::string(to_string(info.param)); });

struct Pairing {
  Vendor writer, reader;
};
std::string pairing_name(const ::testing::TestParamInfo<Pairing>& info) {
  return std::string(to_string(info.param.writer)) + "_to_" + std::string(to_string(info.param.reader));
}
int pairing_index(const Pairing& p) { return 2 * static_cast<int>(p.writer) + static_cast<int>(p.reader); }

class Interop : public MultiProcess, public ::testing::WithParamInterface<Pairing> {};

TEST_P(Interop, SensorStreamAndStateTopics) {
  const int domain = 150 + pairing_index(GetParam());
  expect_transfer(GetParam().writer, GetParam().reader, domain, topic::imu, 5);       // sensor stream
  expect_transfer(GetParam().writer, GetParam().reader, domain, topic::gnss_raw, 5);  // state
}

TEST_P(Interop, LatchedTopicReachesALateJoiner) {
  const int domain = 160 + pairing_index(GetParam());
  ProcessGroup group;
  auto& pub = group.start(probe("pub", GetParam().writer, domain, "deputy1", topic::gnss_ephemeris,
                                {"--count", "3", "--period-ms", "5", "--wait-readers", "0", "--linger-ms",
                                 "-1", "--subject", "G05"}),
                          "pub");
  ASSERT_TRUE(pub.wait_for_line("PUBLISHED 3", 10s)) << group.report();
  // The reader starts after every sample was written: transient-local history gives it the last one.
  auto& sub = group.start(probe("sub", GetParam().reader, domain, "chief", topic::gnss_ephemeris,
                                {"--expect", "1", "--timeout-ms", "10000"}),
                          "late-sub");
  ASSERT_TRUE(sub.wait_for_line("DONE", 15s)) << group.report();
  EXPECT_TRUE(sub.wait_for_line("MSG deputy1 3 ok", 1s)) << group.report();
  EXPECT_EQ(sub.wait_exit(5s), 0) << group.report();
}

// Reads "PEER left <vehicle> <reason> <mono_ns>".
bool parse_left(const std::string& line, std::string& reason, std::int64_t& mono) {
  std::istringstream in(line);
  std::string tag, change, vehicle;
  in >> tag >> change >> vehicle >> reason >> mono;
  return static_cast<bool>(in) && change == "left";
}

TEST_P(Interop, KilledWriterIsReportedLeftWithinOneAndAHalfSeconds) {
  const int domain = 170 + pairing_index(GetParam());
  ProcessGroup group;
  auto& sub = group.start(
      probe("sub", GetParam().reader, domain, "chief", topic::gnss_raw, {"--timeout-ms", "20000"}), "sub");
  ASSERT_TRUE(sub.wait_for_line("READY", 10s)) << group.report();
  auto& pub = group.start(probe("pub", GetParam().writer, domain, "deputy1", topic::gnss_raw,
                                {"--count", "-1", "--period-ms", "50"}),
                          "pub");
  ASSERT_TRUE(sub.wait_for_line("PEER joined deputy1", 10s)) << group.report();
  std::this_thread::sleep_for(300ms);
  const std::int64_t killed = coopnav::testing::monotonic_ns();
  pub.signal(SIGKILL);
  const auto line = sub.wait_for_line("PEER left deputy1", 5s);
  ASSERT_TRUE(line) << group.report();
  std::string reason;
  std::int64_t noticed = 0;
  ASSERT_TRUE(parse_left(*line, reason, noticed)) << *line;
  const double delay_s = static_cast<double>(noticed - killed) * 1e-9;
  std::printf("%s: SIGKILL noticed after %.3f s (%s)\n", pairing_name({GetParam(), 0}).c_str(), delay_s,
              reason.c_str());
  EXPECT_EQ(reason, "liveliness_lost");
  EXPECT_LT(delay_s, 1.5);
}

TEST_P(Interop, CleanShutdownIsReportedAtOnce) {
  const int domain = 180 + pairing_index(GetParam());
  ProcessGroup group;
  auto& sub = group.start(
      probe("sub", GetParam().reader, domain, "chief", topic::nav_state, {"--timeout-ms", "20000"}), "sub");
  ASSERT_TRUE(sub.wait_for_line("READY", 10s)) << group.report();
  auto& pub = group.start(probe("pub", GetParam().writer, domain, "deputy1", topic::nav_state,
                                {"--count", "-1", "--period-ms", "50"}),
                          "pub");
  ASSERT_TRUE(sub.wait_for_line("PEER joined deputy1", 10s)) << group.report();
  const std::int64_t stopped = coopnav::testing::monotonic_ns();
  pub.signal(SIGTERM);
  const auto line = sub.wait_for_line("PEER left deputy1", 5s);
  ASSERT_TRUE(line) << group.report();
  std::string reason;
  std::int64_t noticed = 0;
  ASSERT_TRUE(parse_left(*line, reason, noticed)) << *line;
  std::printf("%s: clean shutdown noticed after %.3f s (%s)\n", pairing_name({GetParam(), 0}).c_str(),
              static_cast<double>(noticed - stopped) * 1e-9, reason.c_str());
  // writer_gone, not a lease expiry: the reader was told.
  EXPECT_EQ(reason, "writer_gone");
  EXPECT_EQ(pub.wait_exit(5s), 0) << group.report();
}

INSTANTIATE_TEST_SUITE_P(Pairings, Interop,
                         ::testing::Values(Pairing{Vendor::cyclone, Vendor::cyclone},
                                           Pairing{Vendor::fastdds, Vendor::fastdds},
                                           Pairing{Vendor::fastdds, Vendor::cyclone},
                                           Pairing{Vendor::cyclone, Vendor::fastdds}),
                         pairing_name);

// The swarm variants of deploy/dds/swarm/ (as shipped: loopback examples only).
std::string swarm_config(const std::string& file) {
  return std::string(COOPNAV_SOURCE_DIR) + "/deploy/dds/swarm/" + file;
}

TEST_F(MultiProcess, SwarmConfigsCarryDataAcrossVendors) {
  expect_transfer(Vendor::cyclone, Vendor::cyclone, 200, topic::nav_state, 3, swarm_config("cyclonedds.xml"),
                  swarm_config("cyclonedds.xml"));
  expect_transfer(Vendor::fastdds, Vendor::fastdds, 201, topic::nav_state, 3, swarm_config("fastdds.xml"),
                  swarm_config("fastdds.xml"));
  expect_transfer(Vendor::fastdds, Vendor::cyclone, 202, topic::nav_state, 3, swarm_config("fastdds.xml"),
                  swarm_config("cyclonedds.xml"));
  expect_transfer(Vendor::cyclone, Vendor::fastdds, 203, topic::gnss_raw, 3, swarm_config("cyclonedds.xml"),
                  swarm_config("fastdds.xml"));
}

TEST_F(MultiProcess, FastddsDiscoveryServerConfigs) {
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    GTEST_SKIP() << "needs its own port 11811: " << why;
  // The reader is the discovery server, the writer its client.
  expect_transfer(Vendor::fastdds, Vendor::fastdds, 204, topic::nav_state, 3,
                  swarm_config("fastdds-discovery-client.xml"), swarm_config("fastdds-discovery-server.xml"));
}

// Twenty participants: 0 all Cyclone, 1 all Fast DDS, 2 alternating.
class Swarm : public MultiProcess, public ::testing::WithParamInterface<int> {};

TEST_P(Swarm, TwentyParticipantsDiscoverEachOther) {
  constexpr int kParticipants = 20;
  const int domain = 190 + GetParam();
  ProcessGroup group;
  for (int i = 0; i < kParticipants; ++i) {
    const Vendor v = GetParam() == 0   ? Vendor::cyclone
                     : GetParam() == 1 ? Vendor::fastdds
                                       : (i % 2 == 0 ? Vendor::cyclone : Vendor::fastdds);
    group.start(probe("swarm", v, domain, "vehicle" + std::to_string(i), topic::vehicle_status,
                      {"--expect-peers", std::to_string(kParticipants - 1), "--timeout-ms", "40000"}),
                "vehicle" + std::to_string(i));
  }
  const auto started = std::chrono::steady_clock::now();
  ASSERT_TRUE(group.wait_all_for("PEERS " + std::to_string(kParticipants - 1), 40s)) << group.report();
  std::printf("%d participants discovered each other in %.2f s\n", kParticipants,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
}

INSTANTIATE_TEST_SUITE_P(Vendors, Swarm, ::testing::Values(0, 1, 2), [](const auto& info) {
  return std::string(info.param == 0 ? "cyclone" : info.param == 1 ? "fastdds" : "mixed");
});

}  // namespace
}  // namespace coopnav::bus
