// The monitor's Foxglove live view across processes, on loopback: a live swarm (the paper's
// two-deputy case, chief on Cyclone DDS, deputies on Fast DDS, each service its own process)
// and `coopnav monitor --foxglove 0`; the reference client, @foxglove/ws-protocol's
// FoxgloveClient (tests/js/foxglove_client.cjs), subscribes, decodes every vehicle's
// foxglove.LocationFix, the formation's FrameTransforms and the chief's coopnav/nav/state from
// the advertised schemas, and sees nothing after it unsubscribed (ctest -R foxglove).
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <string>

#include "live_swarm.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::LiveSwarm;

const std::filesystem::path kJs = std::filesystem::path(COOPNAV_SOURCE_DIR) / "tests" / "js";

std::string node_skip_reason() {
  if (!std::filesystem::exists(kJs / "node_modules" / "@foxglove" / "ws-protocol"))
    return kJs.string() + "/node_modules is absent (scripts/setup runs npm ci there)";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    return "node is not installed (scripts/setup installs nodejs)";
  return {};
}

// The port a monitor's "... on ws://127.0.0.1:PORT" line names; 0 when absent.
int port_of(const std::string& line) {
  const auto colon = line.rfind(':');
  return colon == std::string::npos ? 0 : std::atoi(line.c_str() + colon + 1);
}

TEST(FoxgloveMultiProcess, ReferenceClientDecodesLocationFixAndNavState) {
  if (const std::string why = node_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  constexpr int kDomain = 193;
  LiveSwarm s(kDomain, 4.0, 60.0, 6.0);
  auto& monitor = s.group.start(
      {LiveSwarm::kCoopnav, "monitor", "--foxglove", "0", "--domain", std::to_string(kDomain), "--dds",
       "cyclone", "--scenario", LiveSwarm::kScenario, "--clock", s.clock, "--interval", "5"},
      "monitor");
  const auto line = monitor.wait_for_line("Foxglove WebSocket on ws://127.0.0.1:", 30s);
  ASSERT_TRUE(line) << monitor.output();
  const int port = port_of(*line);
  ASSERT_GT(port, 0) << *line;
  s.start("sensors", "chief");
  s.start("gnss", "chief", {"--cdgnss"});
  s.start("estimator", "chief");
  s.start("gnss", "deputy1");
  s.start("gnss", "deputy2");

  auto& client = s.group.start({"/usr/bin/env", "node", (kJs / "foxglove_client.cjs").string(),
                                "ws://127.0.0.1:" + std::to_string(port), "chief,deputy1,deputy2", "120"},
                               "node");
  const auto rc = client.wait_exit(150s);
  ASSERT_TRUE(rc) << s.group.report();
  EXPECT_EQ(*rc, 0) << client.output() << "\n" << monitor.output();
  EXPECT_TRUE(client.wait_for_line("\"ok\":true", 1s)) << client.output();
  std::printf("%s\n", client.output().c_str());
  monitor.signal(SIGINT);
  EXPECT_EQ(monitor.wait_exit(30s), 0) << monitor.output();
  // The client's closing request was not understood: counted under its reason id.
  EXPECT_TRUE(monitor.wait_for_line("foxglove.unsupported_op", 1s)) << monitor.output();
}

}  // namespace
