// The live swarm across processes: every service of the chief is its own process and DDS
// participant; deputies join and leave at runtime. Join/leave: chief + deputy1, deputy2
// joins at t = 20 s, is SIGKILLed at t = 40 s and restarted at t = 55 s (simulated time,
// run faster than real time); the chief's nav/state (as the monitor's JSON shows it) must
// use 1, 2, 1, 2 deputies in those phases, the CDGNSS engine of deputy2 must be created,
// dropped and recreated, and every other process must end cleanly.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/services/record/mcap_reader.hpp"
#include "coopnav/testing/processes.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::ProcessGroup;

const std::string kCoopnav = COOPNAV_EXE;
const std::string kScenario = std::string(COOPNAV_SOURCE_DIR) + "/sim/scenarios/paper/mu0_dchi70_r100.yaml";
constexpr double kRate = 3.0;          // simulated seconds per wall second
constexpr double kDuration_s = 120.0;  // room for late joins on a loaded machine (see run_join_leave)

std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double number_after(const std::string& line, const std::string& key) {
  const auto p = line.find("\"" + key + "\":");
  if (p == std::string::npos) return -1.0;
  return std::stod(line.substr(p + key.size() + 3));
}

struct Swarm {
  ProcessGroup group;
  std::string clock;
  int domain;
  std::int64_t anchor_ns;

  Swarm(int domain_id, double lead_s) : domain(domain_id) {
    anchor_ns = unix_now_ns() + static_cast<std::int64_t>(lead_s * 1e9);
    char rate[16];
    std::snprintf(rate, sizeof rate, "%g", kRate);
    clock = std::string("sim:scenario:") + rate + ":" + std::to_string(anchor_ns);
  }
  std::vector<std::string> service(const std::string& name, const std::string& vehicle,
                                   const std::string& dds, std::vector<std::string> extra = {}) const {
    std::vector<std::string> argv{
        kCoopnav,     name,      "--vehicle", vehicle, "--domain",   std::to_string(domain),     "--dds", dds,
        "--scenario", kScenario, "--clock",   clock,   "--duration", std::to_string(kDuration_s)};
    // The estimator flies the cooperative filter only; the evaluator beside it scores it.
    if (name == "estimator") argv.push_back("--evaluate");
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  }
  // Sleeps until the simulated time t_s of the run.
  void wait_until_sim(double t_s) const {
    const std::int64_t wall_ns = anchor_ns + static_cast<std::int64_t>(t_s / kRate * 1e9);
    const std::int64_t d = wall_ns - unix_now_ns();
    if (d > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(d));
  }
};

class SwarmMultiProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why)) {
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
    }
  }
};

// The simulated time of the first chief nav/state at or after `from_s` that the monitor printed with
// `n` deputies in the filter, waiting for it up to `wall`; nullopt when none came.
std::optional<double> wait_for_deputies(const ChildProcess& monitor, double from_s, int n,
                                        std::chrono::seconds wall) {
  const auto deadline = std::chrono::steady_clock::now() + wall;
  do {
    for (const std::string& l : monitor.lines()) {
      if (l.find("\"event\":\"nav\"") == std::string::npos) continue;
      const double t = number_after(l, "t_s");
      if (t >= from_s && number_after(l, "n_deputies") == static_cast<double>(n)) return t;
    }
    std::this_thread::sleep_for(100ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return std::nullopt;
}

// deputy2 joins at t = 20 s, is SIGKILLed a while after the chief first fuses it, and starts
// again later. The phases are taken from when the chief's filter first counts deputy2 (a process
// start, discovery and the first fixed baseline take a few wall seconds, more on a loaded machine),
// not from fixed times.
void run_join_leave(int domain, const std::string& chief_dds, const std::string& deputy_dds) {
  Swarm s(domain, 4.0);
  auto& monitor =
      s.group.start({kCoopnav, "monitor", "--json", "--domain", std::to_string(domain), "--dds", chief_dds,
                     "--scenario", kScenario, "--clock", s.clock, "--until", std::to_string(kDuration_s + 2)},
                    "monitor");
  auto& sensors = s.group.start(s.service("sensors", "chief", chief_dds), "chief/sensors");
  auto& gnss = s.group.start(s.service("gnss", "chief", chief_dds, {"--cdgnss"}), "chief/gnss");
  auto& vision = s.group.start(s.service("vision", "chief", chief_dds), "chief/vision");
  auto& estimator = s.group.start(s.service("estimator", "chief", chief_dds), "chief/estimator");
  auto& deputy1 = s.group.start(s.service("gnss", "deputy1", deputy_dds), "deputy1/gnss");

  s.wait_until_sim(20.0);
  auto* deputy2 = &s.group.start(s.service("gnss", "deputy2", deputy_dds), "deputy2/gnss");
  const auto joined_s = wait_for_deputies(monitor, 20.0, 2, 60s);
  ASSERT_TRUE(joined_s) << "deputy2 never in the chief's filter\n" << s.group.report();
  const double kill_s = std::max(40.0, *joined_s + 7.0);
  ASSERT_LT(kill_s, 60.0) << "deputy2 joined too late for the run's phases\n" << s.group.report();
  s.wait_until_sim(kill_s);
  deputy2->signal(SIGKILL);
  EXPECT_EQ(deputy2->wait_exit(5s), 128 + SIGKILL) << s.group.report();
  const double restart_s = kill_s + 15.0;
  s.wait_until_sim(restart_s);
  deputy2 = &s.group.start(s.service("gnss", "deputy2", deputy_dds), "deputy2/gnss again");
  const auto rejoined_s = wait_for_deputies(monitor, restart_s, 2, 60s);
  ASSERT_TRUE(rejoined_s) << "deputy2 never back in the chief's filter\n" << s.group.report();
  ASSERT_LT(*rejoined_s + 12.0, kDuration_s) << "deputy2 rejoined too late\n" << s.group.report();

  const auto wall_left = std::chrono::seconds(static_cast<int>((kDuration_s + 15.0) / kRate) + 20);
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy1, deputy2, &monitor}) {
    EXPECT_EQ(p->wait_exit(wall_left), 0) << p->name() << "\n" << s.group.report();
  }
  EXPECT_EQ(estimator.wait_exit(20s), 0) << s.group.report();

  // Deputies in the chief's filter per phase (windows clear of the transitions).
  struct Phase {
    double from_s, to_s;
    std::size_t deputies;
  };
  // One deputy before the join; two from the first fused epoch to the kill (a second clear of both);
  // one again 8 s after the kill (deputy2's data ages out of the filter's window); two after the
  // rejoin.
  const Phase phases[] = {{8, 18, 1},
                          {*joined_s + 1.0, kill_s - 1.0, 2},
                          {kill_s + 8.0, kill_s + 14.0, 1},
                          {*rejoined_s + 1.0, *rejoined_s + 12.0, 2}};
  for (const Phase& ph : phases) {
    int lines = 0, matching = 0;
    for (const std::string& l : monitor.lines()) {
      if (l.find("\"event\":\"nav\"") == std::string::npos) continue;
      const double t = number_after(l, "t_s");
      if (t < ph.from_s || t > ph.to_s) continue;
      ++lines;
      if (number_after(l, "n_deputies") == static_cast<double>(ph.deputies)) ++matching;
    }
    EXPECT_GE(lines, 8) << "phase " << ph.from_s << "-" << ph.to_s << " s\n" << s.group.report();
    EXPECT_EQ(matching, lines) << "phase " << ph.from_s << "-" << ph.to_s << " s: " << matching << " of "
                               << lines << " nav/state with " << ph.deputies << " deputies\n"
                               << s.group.report();
  }
  // The engine of deputy2 was created, dropped and created again; deputy1's never dropped.
  EXPECT_EQ(gnss.count_lines("engine created for deputy2"), 2u) << gnss.output();
  EXPECT_EQ(gnss.count_lines("engine dropped for deputy2"), 1u) << gnss.output();
  EXPECT_EQ(gnss.count_lines("engine created for deputy1"), 1u) << gnss.output();
  EXPECT_EQ(gnss.count_lines("engine dropped for deputy1"), 0u) << gnss.output();
  // The monitor saw deputy2 leave (liveliness lost after SIGKILL) and come back.
  std::size_t d2_left = 0, d2_joined = 0;
  for (const std::string& l : monitor.lines()) {
    if (l.find("\"vehicle\":\"deputy2\"") == std::string::npos ||
        l.find("\"event\":\"peer\"") == std::string::npos)
      continue;
    if (l.find("\"change\":\"left\"") != std::string::npos) ++d2_left;
    if (l.find("\"change\":\"joined\"") != std::string::npos) ++d2_joined;
  }
  EXPECT_GE(d2_left, 1u) << monitor.output();
  EXPECT_GE(d2_joined, 2u) << monitor.output();
  EXPECT_EQ(estimator.count_lines("evaluate: summary coop"), 1u) << estimator.output();
}

TEST_F(SwarmMultiProcess, JoinLeaveMixedVendors) { run_join_leave(181, "cyclone", "fastdds"); }
TEST_F(SwarmMultiProcess, JoinLeaveFastdds) { run_join_leave(183, "fastdds", "fastdds"); }
TEST_F(SwarmMultiProcess, JoinLeaveCyclone) { run_join_leave(186, "cyclone", "cyclone"); }

}  // namespace

namespace {

// The launcher: a killed service is restarted by the on-failure policy (and the chief's
// engine for it recreated), SIGTERM stops every process, the summary lists them.
TEST_F(SwarmMultiProcess, LauncherRestartsKilledServiceAndStopsOnSigterm) {
  const std::string manifest = ::testing::TempDir() + "/swarm_launch_test.yaml";
  {
    std::FILE* f = std::fopen(manifest.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f,
                 "name: launcher-test\nscenario: %s\ndomain: 182\nclock_rate: 3\nduration_s: 200\nrestart: "
                 "on-failure\n"
                 "max_restarts: 2\nrestart_delay_s: 3\nmonitor: true\nvehicles:\n  - {id: chief, role: "
                 "chief, dds: cyclone}\n"
                 "  - {id: deputy1, role: deputy, dds: fastdds}\n",
                 kScenario.c_str());
    std::fclose(f);
  }
  const std::string flight =
      ::testing::TempDir() + "/swarm_launch_test_" + std::to_string(::getpid()) + ".mcap";
  ProcessGroup group;
  auto& launcher = group.start({kCoopnav, "launch", manifest, "--json", "--record", flight}, "launch");
  const auto started = launcher.wait_for_line("started deputy1/gnss (pid ", 30s);
  ASSERT_TRUE(started) << group.report();
  ASSERT_TRUE(launcher.wait_for_line("engine created for deputy1", 30s)) << group.report();
  const pid_t deputy = static_cast<pid_t>(std::stol(started->substr(started->find("(pid ") + 5)));
  ASSERT_GT(deputy, 1);
  ASSERT_EQ(::kill(deputy, SIGKILL), 0);
  ASSERT_TRUE(launcher.wait_for_line("deputy1/gnss ended: killed", 10s)) << group.report();
  // Restarted by policy; the chief drops the engine and recreates it from the new data.
  const auto deadline = std::chrono::steady_clock::now() + 40s;
  while (std::chrono::steady_clock::now() < deadline &&
         launcher.count_lines("engine created for deputy1") < 2)
    std::this_thread::sleep_for(100ms);
  EXPECT_EQ(launcher.count_lines("started deputy1/gnss"), 2u) << group.report();
  EXPECT_EQ(launcher.count_lines("engine dropped for deputy1"), 1u) << group.report();
  EXPECT_EQ(launcher.count_lines("engine created for deputy1"), 2u) << group.report();
  launcher.signal(SIGTERM);
  EXPECT_EQ(launcher.wait_exit(20s), 0) << group.report();
  EXPECT_EQ(launcher.count_lines("launch: summary of launcher-test"), 1u) << group.report();
  EXPECT_EQ(launcher.count_lines("deputy1/gnss           starts 2 crashes 1"), 1u) << group.report();
  for (const char* service : {"chief/sensors", "chief/gnss", "chief/vision", "chief/estimator",
                              "ground/monitor", "ground/record"}) {
    EXPECT_EQ(launcher.count_lines(std::string(service) + " ended: exit 0"), 1u) << service << "\n"
                                                                                 << group.report();
  }
  // --record: the recorder closed the flight's file on the stop; it holds both of deputy1's runs.
  std::map<std::string, std::set<std::string>> senders;  // topic -> vehicles
  const coopnav::record::ReadResult r = coopnav::record::read_mcap(
      flight, [&](const coopnav::record::Message&, const coopnav::record::Channel& ch) {
        senders[ch.topic].insert(ch.metadata.at("vehicle"));
      });
  EXPECT_TRUE(r.complete) << flight << ": " << r.truncation;
  EXPECT_NO_THROW(coopnav::record::read_summary(flight)) << "no summary: the recorder was not closed";
  EXPECT_EQ(senders["coopnav/gnss/raw"], (std::set<std::string>{"chief", "deputy1"}));
  EXPECT_EQ(senders["coopnav/nav/state"], (std::set<std::string>{"chief"}));
  std::remove(manifest.c_str());
  std::remove(flight.c_str());
}

}  // namespace

namespace {

// Eight deputies on one chief: every baseline from the CDGNSS engine (one RTKLIB rtk_t per
// deputy, discovered from gnss/raw), and the chief's filter fuses all eight.
TEST_F(SwarmMultiProcess, EightDeputiesAllFusedFromTheEngine) {
  const std::string scenario = std::string(COOPNAV_SOURCE_DIR) + "/sim/scenarios/swarm/eight_deputies.yaml";
  constexpr int kDomain = 184;
  constexpr double kRate8 = 4.0, kDuration8_s = 40.0;
  const std::int64_t anchor_ns = unix_now_ns() + 5'000'000'000;
  const std::string clock = "sim:scenario:4:" + std::to_string(anchor_ns);
  ProcessGroup group;
  auto service = [&](const std::string& name, const std::string& vehicle,
                     std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{
        kCoopnav,     name,     "--vehicle", vehicle, "--domain",   std::to_string(kDomain),
        "--scenario", scenario, "--clock",   clock,   "--duration", std::to_string(kDuration8_s)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  auto& monitor =
      group.start({kCoopnav, "monitor", "--json", "--domain", std::to_string(kDomain), "--scenario", scenario,
                   "--clock", clock, "--until", std::to_string(kDuration8_s + 2)},
                  "monitor");
  auto& sensors = group.start(service("sensors", "chief"), "chief/sensors");
  auto& gnss = group.start(service("gnss", "chief", {"--cdgnss"}), "chief/gnss");
  auto& vision = group.start(service("vision", "chief"), "chief/vision");
  auto& estimator = group.start(service("estimator", "chief"), "chief/estimator");
  std::vector<ChildProcess*> deputies;
  for (int j = 1; j <= 8; ++j)
    deputies.push_back(
        &group.start(service("gnss", "deputy" + std::to_string(j)), "deputy" + std::to_string(j) + "/gnss"));

  const auto wall = std::chrono::seconds(static_cast<int>(kDuration8_s / kRate8) + 40);
  for (ChildProcess* p : deputies) EXPECT_EQ(p->wait_exit(wall), 0) << p->name() << "\n" << group.report();
  for (ChildProcess* p : {&sensors, &gnss, &vision, &monitor})
    EXPECT_EQ(p->wait_exit(wall), 0) << p->name() << "\n" << group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << group.report();

  for (int j = 1; j <= 8; ++j) {
    const std::string d = "deputy" + std::to_string(j);
    // One engine per deputy, never dropped; its baselines are the engine's fixed or float solutions.
    EXPECT_EQ(gnss.count_lines("engine created for " + d + " "), 1u) << gnss.output();
    EXPECT_EQ(gnss.count_lines("engine dropped for " + d + " "), 0u) << gnss.output();
    std::size_t solved = 0;
    for (const std::string& l : gnss.lines()) {
      if (l.find("cdgnss: " + d + ": ") != 0) continue;
      const auto p = l.find("baselines published");
      ASSERT_NE(p, std::string::npos) << l;
      solved = std::stoul(l.substr(l.rfind(", ", p) + 2));
    }
    EXPECT_GE(solved, 25u) << d << "\n" << gnss.output();
    // The estimator fused this deputy.
    std::size_t fused = 0;
    for (const std::string& l : estimator.lines())
      if (l.find("estimator: deputy " + d + " fused ") == 0)
        fused = std::stoul(l.substr(l.find(" fused ") + 7));
    EXPECT_GE(fused, 20u) << d << "\n" << estimator.output();
  }
  // Every nav/state well into the run has all eight deputies in the filter.
  int lines = 0, eight = 0;
  for (const std::string& l : monitor.lines()) {
    if (l.find("\"event\":\"nav\"") == std::string::npos) continue;
    const double t = number_after(l, "t_s");
    if (t < 15.0 || t > 36.0) continue;
    ++lines;
    if (number_after(l, "n_deputies") == 8.0) ++eight;
  }
  EXPECT_GE(lines, 20) << group.report();
  EXPECT_EQ(eight, lines) << eight << " of " << lines << " nav/state with 8 deputies\n" << group.report();
}

// A deputy added to and removed from a running launcher from another shell
// (`coopnav launch MANIFEST --add ID`, `--remove ID`, through its control FIFO).
TEST_F(SwarmMultiProcess, LauncherAddsAndRemovesAVehicleWhileRunning) {
  const std::string manifest = ::testing::TempDir() + "/swarm_add_test.yaml";
  const std::string control = ::testing::TempDir() + "/swarm_add_test.ctl";
  {
    std::FILE* f = std::fopen(manifest.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(
        f,
        "name: add-test\nscenario: %s\ndomain: 185\nclock_rate: 3\nduration_s: 200\nrestart: on-failure\n"
        "monitor: false\nvehicles:\n  - {id: chief, role: chief, dds: cyclone}\n"
        "  - {id: deputy1, role: deputy, dds: cyclone}\n",
        kScenario.c_str());
    std::fclose(f);
  }
  ProcessGroup group;
  auto& launcher = group.start({kCoopnav, "launch", manifest, "--control", control}, "launch");
  ASSERT_TRUE(launcher.wait_for_line("engine created for deputy1", 40s)) << group.report();
  auto control_cmd = [&](std::vector<std::string> args, const std::string& name) {
    std::vector<std::string> argv{kCoopnav, "launch", manifest, "--control", control};
    argv.insert(argv.end(), args.begin(), args.end());
    auto& p = group.start(argv, name);
    return p.wait_exit(10s);
  };
  EXPECT_EQ(control_cmd({"--add", "deputy2", "--vehicle-dds", "fastdds"}, "add deputy2"), 0)
      << group.report();
  ASSERT_TRUE(launcher.wait_for_line("engine created for deputy2", 30s)) << group.report();
  EXPECT_EQ(launcher.count_lines("deputy2 joins at t="), 1u) << group.report();
  // Bad requests are rejected with the reason and change nothing.
  EXPECT_EQ(control_cmd({"--add", "deputy2"}, "add deputy2 again"), 0);
  EXPECT_EQ(control_cmd({"--add", "nobody"}, "add nobody"), 0);
  ASSERT_TRUE(launcher.wait_for_line("nobody is not a vehicle of scenario", 10s)) << group.report();
  EXPECT_EQ(launcher.count_lines("deputy2 is running already"), 1u) << group.report();
  // Removed: its process ends cleanly and the chief drops its engine; deputy1 stays.
  EXPECT_EQ(control_cmd({"--remove", "deputy2"}, "remove deputy2"), 0) << group.report();
  ASSERT_TRUE(launcher.wait_for_line("deputy2/gnss ended: exit 0", 15s)) << group.report();
  ASSERT_TRUE(launcher.wait_for_line("engine dropped for deputy2", 20s)) << group.report();
  EXPECT_EQ(launcher.count_lines("engine dropped for deputy1"), 0u) << group.report();
  launcher.signal(SIGTERM);
  EXPECT_EQ(launcher.wait_exit(20s), 0) << group.report();
  EXPECT_EQ(launcher.count_lines("launch:   deputy2/gnss           starts 1 crashes 0 last exit 0"), 1u)
      << group.report();
  EXPECT_EQ(launcher.count_lines("2 control requests rejected"), 1u) << group.report();
  // No launcher listening any more: the request fails with the reason.
  EXPECT_EQ(control_cmd({"--add", "deputy2"}, "add without launcher"), 1) << group.report();
  std::remove(manifest.c_str());
}

}  // namespace
