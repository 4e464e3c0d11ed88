// The launcher's decisions without processes (GIVEN/WHEN/THEN): scheduled starts and stops, the
// restart policies with max_restarts and restart_delay_s, a stop with its kill deadline, add and
// remove requests, the command lines and the summary. Events and clocks are fed by hand.
#include "coopnav/services/launch/supervisor.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <string>
#include <vector>

namespace coopnav::launch {
namespace {

constexpr std::int64_t kSecond_ns = 1'000'000'000;

// A chief with two services, deputy1 from the start, deputy2 scheduled from 20 s to 40 s.
Manifest manifest(RestartPolicy restart = RestartPolicy::on_failure) {
  Manifest m;
  m.name = "test-swarm";
  m.scenario = "/data/scenario.yaml";
  m.domain = 7;
  m.rate = 4.0;
  m.restart = restart;
  m.max_restarts = 2;
  m.restart_delay_s = 3.0;
  m.monitor = false;
  m.services = {{"chief", "gnss", "cyclone", true, 0.0, -1.0, {}},
                {"chief", "estimator", "cyclone", true, 0.0, -1.0, {"--evaluate"}},
                {"deputy1", "gnss", "fastdds", false, 0.0, -1.0, {}},
                {"deputy2", "gnss", "fastdds", false, 20.0, 40.0, {}}};
  return m;
}

RunPlan plan() {
  RunPlan p;
  p.exe = "/opt/coopnav/bin/coopnav";
  p.clock = "sim:scenario:4:1700000000000000000";
  p.duration_s = 100.0;
  p.scenario_name = "paper";
  p.vehicles = {{"chief", true}, {"deputy1", false}, {"deputy2", false}, {"deputy3", false}};
  return p;
}

constexpr std::size_t kChiefGnss = 0, kChiefEstimator = 1, kDeputy1 = 2, kDeputy2 = 3;

Now at(double run_s, double wall_s) { return {run_s, static_cast<std::int64_t>(wall_s * 1e9)}; }

std::vector<std::size_t> of_kind(const std::vector<Action>& actions, Action::Kind kind) {
  std::vector<std::size_t> out;
  for (const auto& a : actions)
    if (a.kind == kind) out.push_back(a.process);
  return out;
}
std::vector<std::string> reports(const std::vector<Action>& actions) {
  std::vector<std::string> out;
  for (const auto& a : actions)
    if (a.kind == Action::Kind::report) out.push_back(a.text);
  return out;
}
using Ids = std::vector<std::size_t>;
using Lines = std::vector<std::string>;

// Starts everything due at t = 0.
Supervisor running(RestartPolicy restart = RestartPolicy::on_failure) {
  Supervisor s(manifest(restart), plan());
  s.tick(at(0.0, 100.0));
  return s;
}

TEST(Supervisor, ServicesStartHalfAWallSecondAheadAndAScheduledVehicleLeavesAtItsStop) {
  // GIVEN a supervisor at 4x before the run's start
  Supervisor s(manifest(), plan());
  // WHEN the clock passes t = -2 s (half a wall second before t = 0), 18 s and 40 s
  const auto early = s.tick(at(-2.1, 0.0));
  const auto at_start = s.tick(at(-2.0, 0.1));
  const auto before = s.tick(at(17.9, 5.0));
  const auto join = s.tick(at(18.0, 5.1));
  const auto again = s.tick(at(30.0, 8.0));
  const auto leave = s.tick(at(40.0, 10.0));
  // THEN the first services start at -2 s, deputy2 at 18 s, and it is asked to stop at 40 s
  EXPECT_TRUE(early.empty());
  EXPECT_EQ(of_kind(at_start, Action::Kind::start), (Ids{kChiefGnss, kChiefEstimator, kDeputy1}));
  EXPECT_TRUE(before.empty());
  EXPECT_EQ(of_kind(join, Action::Kind::start), (Ids{kDeputy2}));
  EXPECT_TRUE(again.empty());
  EXPECT_EQ(reports(leave), (Lines{"deputy2/gnss leaves at t=40.0 s (scheduled)"}));
  EXPECT_EQ(of_kind(leave, Action::Kind::terminate), (Ids{kDeputy2}));
  // AND its end is no crash and starts nothing again
  const auto ended = s.exited(kDeputy2, ExitStatus::killed(SIGTERM), at(40.5, 10.2));
  EXPECT_EQ(reports(ended), (Lines{"deputy2/gnss ended: killed by Terminated"}));
  EXPECT_TRUE(s.tick(at(60.0, 30.0)).empty());
  EXPECT_EQ(s.processes()[kDeputy2].crashes, 0);
  EXPECT_TRUE(s.processes()[kDeputy2].finished);
  EXPECT_EQ(s.exit_code(), 0);
}

TEST(Supervisor, AScheduledVehicleWhoseWindowHasPassedNeverStarts) {
  // GIVEN deputy2 scheduled from 120 s in a run of 100 s
  Manifest m = manifest();
  m.services[kDeputy2].start_s = 120.0;
  m.services[kDeputy2].stop_s = -1.0;
  Supervisor s(m, plan());
  s.tick(at(0.0, 0.0));
  // WHEN the run reaches its end and the others end cleanly
  const auto end = s.tick(at(100.0, 25.0));
  for (std::size_t p : {kChiefGnss, kChiefEstimator, kDeputy1})
    s.exited(p, ExitStatus::exited(0), at(100.2, 25.1));
  // THEN deputy2 is given up with the reason, the run is done, and it is no failure
  EXPECT_EQ(reports(end), (Lines{"deputy2/gnss not started: its start at t=120.0 s is past the run's end"}));
  EXPECT_TRUE(s.done());
  EXPECT_EQ(s.processes()[kDeputy2].starts, 0);
  EXPECT_EQ(s.exit_code(), 0);
}

TEST(Supervisor, OnFailureRestartsACrashAfterTheDelayUntilMaxRestartsIsPassed) {
  // GIVEN the on-failure policy, max_restarts 2, restart_delay_s 3
  Supervisor s = running();
  // WHEN deputy1 is killed
  const auto crash1 = s.exited(kDeputy1, ExitStatus::killed(SIGKILL), at(10.0, 102.0));
  // THEN it is started again 3 wall seconds later, not before
  EXPECT_EQ(reports(crash1), (Lines{"deputy1/gnss ended: killed by Killed",
                                    "restarting deputy1/gnss in 3.0 s (crash 1 of at most 2)"}));
  EXPECT_TRUE(s.tick(at(11.0, 104.9)).empty());
  EXPECT_FALSE(s.done());
  EXPECT_EQ(of_kind(s.tick(at(12.0, 105.0)), Action::Kind::start), (Ids{kDeputy1}));
  EXPECT_EQ(s.processes()[kDeputy1].starts, 2);
  // WHEN it fails twice more
  s.exited(kDeputy1, ExitStatus::exited(1), at(13.0, 107.0));
  s.tick(at(14.0, 110.0));
  const auto crash3 = s.exited(kDeputy1, ExitStatus::exited(1), at(15.0, 112.0));
  // THEN the third crash is beyond max_restarts: it stays down, and the launcher will exit 1
  EXPECT_EQ(reports(crash3), (Lines{"deputy1/gnss ended: exit 1",
                                    "deputy1/gnss not restarted: crash 3, more than max_restarts 2"}));
  EXPECT_TRUE(s.tick(at(16.0, 130.0)).empty());
  EXPECT_EQ(s.processes()[kDeputy1].starts, 3);
  EXPECT_EQ(s.processes()[kDeputy1].crashes, 3);
  EXPECT_EQ(s.exit_code(), 1);
}

TEST(Supervisor, OnFailureLeavesACleanExitAloneAndNeverRestartsNothing) {
  // GIVEN the on-failure and the never policies
  Supervisor on_failure = running(RestartPolicy::on_failure);
  Supervisor never = running(RestartPolicy::never);
  // WHEN deputy1 exits 0 under the first and crashes under the second
  const auto clean = on_failure.exited(kDeputy1, ExitStatus::exited(0), at(50.0, 110.0));
  const auto crash = never.exited(kDeputy1, ExitStatus::exited(2), at(50.0, 110.0));
  // THEN neither is restarted; only the crash counts, and fails the launcher
  EXPECT_EQ(reports(clean), (Lines{"deputy1/gnss ended: exit 0"}));
  EXPECT_EQ(reports(crash), (Lines{"deputy1/gnss ended: exit 2"}));
  EXPECT_TRUE(on_failure.processes()[kDeputy1].finished);
  EXPECT_TRUE(never.processes()[kDeputy1].finished);
  EXPECT_EQ(never.processes()[kDeputy1].crashes, 1);
  EXPECT_TRUE(of_kind(never.tick(at(60.0, 200.0)), Action::Kind::start).empty());
  EXPECT_EQ(on_failure.exit_code(), 0);
  EXPECT_EQ(never.exit_code(), 1);
}

TEST(Supervisor, AlwaysRestartsACleanExitBeforeTheRunsEndButNotAfter) {
  // GIVEN the always policy
  Supervisor s = running(RestartPolicy::always);
  // WHEN deputy1 exits 0 at t = 50 s, and again at the run's end
  const auto mid = s.exited(kDeputy1, ExitStatus::exited(0), at(50.0, 110.0));
  s.tick(at(62.0, 113.0));
  const auto end = s.exited(kDeputy1, ExitStatus::exited(0), at(100.0, 125.0));
  // THEN the first end is restarted (no crash counted), the second is not
  EXPECT_EQ(reports(mid).size(), 2u);
  EXPECT_EQ(s.processes()[kDeputy1].starts, 2);
  EXPECT_EQ(s.processes()[kDeputy1].crashes, 0);
  EXPECT_EQ(reports(end), (Lines{"deputy1/gnss ended: exit 0"}));
  EXPECT_TRUE(s.processes()[kDeputy1].finished);
}

TEST(Supervisor, AStopTerminatesEveryRunningProcessAndKillsThemAfterTheDeadline) {
  // GIVEN a run with deputy1 waiting for its restart
  Supervisor s = running();
  s.exited(kDeputy1, ExitStatus::killed(SIGSEGV), at(10.0, 101.0));
  // WHEN the launcher is asked to stop, twice, and the processes do not end within 5 s
  const auto stop = s.stop(at(11.0, 102.0));
  const auto repeated = s.stop(at(11.1, 102.1));
  const auto before = s.tick(at(30.0, 106.9));
  const auto deadline = s.tick(at(31.0, 107.0));
  const auto later = s.tick(at(32.0, 107.5));
  // THEN each running process gets SIGTERM once, SIGKILL once after 5 s, and the restart is dropped
  EXPECT_EQ(reports(stop), (Lines{"stopping every process"}));
  EXPECT_EQ(of_kind(stop, Action::Kind::terminate), (Ids{kChiefGnss, kChiefEstimator}));
  EXPECT_TRUE(repeated.empty());
  EXPECT_TRUE(before.empty());
  EXPECT_EQ(of_kind(deadline, Action::Kind::kill), (Ids{kChiefGnss, kChiefEstimator}));
  EXPECT_TRUE(later.empty());
  EXPECT_FALSE(s.done());
  // AND once they ended the run is done; ends that were asked for are no crash and no failure
  s.exited(kChiefGnss, ExitStatus::exited(0), at(32.0, 107.6));
  s.exited(kChiefEstimator, ExitStatus::killed(SIGKILL), at(32.0, 107.6));
  EXPECT_TRUE(s.done());
  EXPECT_EQ(s.processes()[kChiefEstimator].crashes, 0);
  EXPECT_EQ(s.exit_code(), 0);
}

TEST(Supervisor, AnAddStartsAScenarioDeputyOnceAndBadRequestsAreRejectedWithTheReason) {
  // GIVEN a running swarm
  Supervisor s = running();
  // WHEN deputy3 is added on Fast DDS at t = 30 s, then again, and bad requests come
  const auto add = s.control("add deputy3 fastdds", at(30.0, 107.0));
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"add deputy3", "deputy3 is running already"},
      {"add deputy1 cyclone", "deputy1 is running already"},
      {"add nobody", "nobody is not a vehicle of scenario paper"},
      {"add chief", "the chief is part of the manifest; add deputies"},
      {"add deputy2 opendds", "vendor 'opendds': expected cyclone or fastdds"},
      {"launch deputy2", "expected 'add ID [VENDOR]' or 'remove ID'"},
  };
  // THEN the new deputy's gnss service starts at once on its vendor
  EXPECT_EQ(reports(add), (Lines{"deputy3 joins at t=30.0 s (added, fastdds)"}));
  ASSERT_EQ(of_kind(add, Action::Kind::start), (Ids{4}));
  const Process& p = s.processes()[4];
  EXPECT_EQ(p.label, "deputy3/gnss");
  EXPECT_EQ(p.argv,
            (std::vector<std::string>{"/opt/coopnav/bin/coopnav", "gnss", "--vehicle", "deputy3", "--domain",
                                      "7", "--dds", "fastdds", "--scenario", "/data/scenario.yaml", "--clock",
                                      "sim:scenario:4:1700000000000000000", "--duration", "100"}));
  // AND every bad request changes nothing, is reported with its reason and counted
  for (const auto& [line, why] : bad) {
    SCOPED_TRACE(line);
    const auto r = s.control(line, at(31.0, 107.5));
    EXPECT_EQ(reports(r), (Lines{"control '" + line + "' rejected: " + why}));
    EXPECT_EQ(r.size(), 1u);
  }
  EXPECT_EQ(s.processes().size(), 5u);
  EXPECT_EQ(s.control_rejected(), bad.size());
}

TEST(Supervisor, AnAddAtTheRunsEndOrWhileStoppingIsRefused) {
  // GIVEN a running swarm
  Supervisor s = running();
  // WHEN deputy3 is added at the run's end, and after a stop
  const auto late = s.control("add deputy3", at(100.0, 125.0));
  s.stop(at(101.0, 126.0));
  const auto stopping = s.control("add deputy3", at(101.0, 126.0));
  // THEN both are rejected: the run is ending
  EXPECT_EQ(reports(late), (Lines{"control 'add deputy3' rejected: the run is ending"}));
  EXPECT_EQ(reports(stopping), (Lines{"control 'add deputy3' rejected: the run is ending"}));
  EXPECT_EQ(s.processes().size(), 4u);
}

TEST(Supervisor, ARemoveStopsAVehicleWithoutAFailureAndAScheduledOneBeforeItsStart) {
  // GIVEN a running swarm, deputy2 still waiting for its start at 20 s
  Supervisor s = running();
  // WHEN deputy1 and deputy2 are removed, then deputy1 again and the chief
  const auto remove1 = s.control("remove deputy1", at(10.0, 102.0));
  const auto remove2 = s.control("remove deputy2", at(10.0, 102.0));
  const auto again = s.control("remove deputy1", at(10.5, 102.1));
  const auto chief = s.control("remove chief", at(10.5, 102.1));
  // THEN deputy1 gets SIGTERM, deputy2 will never start, the others are rejected
  EXPECT_EQ(reports(remove1), (Lines{"deputy1 leaves at t=10.0 s (removed)"}));
  EXPECT_EQ(of_kind(remove1, Action::Kind::terminate), (Ids{kDeputy1}));
  EXPECT_EQ(reports(remove2), (Lines{"deputy2 leaves at t=10.0 s (removed)"}));
  EXPECT_TRUE(of_kind(remove2, Action::Kind::terminate).empty());
  EXPECT_EQ(reports(again), (Lines{"control 'remove deputy1' rejected: deputy1 is not running"}));
  EXPECT_EQ(reports(chief),
            (Lines{"control 'remove chief' rejected: the chief cannot be removed; stop the launcher"}));
  EXPECT_TRUE(s.tick(at(25.0, 106.0)).empty());
  // AND deputy1's end is no crash, is not restarted, and the launcher does not fail for it
  s.exited(kDeputy1, ExitStatus::killed(SIGTERM), at(10.5, 102.2));
  EXPECT_TRUE(s.tick(at(30.0, 110.0)).empty());
  EXPECT_EQ(s.processes()[kDeputy1].crashes, 0);
  EXPECT_EQ(s.exit_code(), 0);
  // AND a removed vehicle may be added again
  EXPECT_EQ(of_kind(s.control("add deputy1", at(31.0, 111.0)), Action::Kind::start), (Ids{4}));
}

TEST(Supervisor, CommandLinesCarryTheRunsSettingsTheChiefsCdgnssAndTheExtraArguments) {
  // GIVEN a manifest with the monitor, every vehicle moved to Fast DDS and a JSON monitor
  Manifest m = manifest();
  m.monitor = true;
  RunPlan p = plan();
  p.dds_override = "fastdds";
  p.json_monitor = true;
  // WHEN the supervisor lays out its processes
  const Supervisor s(m, p);
  // THEN the chief's gnss runs --cdgnss, extra arguments come last, the monitor ends a second late
  ASSERT_EQ(s.processes().size(), 5u);
  const auto& gnss = s.processes()[kChiefGnss].argv;
  EXPECT_EQ(gnss[1], "gnss");
  EXPECT_EQ(gnss[7], "fastdds");
  EXPECT_EQ(gnss.back(), "--cdgnss");
  EXPECT_EQ(s.processes()[kChiefEstimator].argv.back(), "--evaluate");
  EXPECT_EQ(s.processes()[kDeputy1].argv.back(), "100");
  EXPECT_EQ(s.processes()[4].label, "ground/monitor");
  EXPECT_EQ(s.processes()[4].argv,
            (std::vector<std::string>{"/opt/coopnav/bin/coopnav", "monitor", "--domain", "7", "--scenario",
                                      "/data/scenario.yaml", "--clock", "sim:scenario:4:1700000000000000000",
                                      "--until", "101.000000", "--json"}));
}

TEST(Supervisor, ARecordPathAddsARecorderOnTheRunsClockUntilASecondAfterItsEnd) {
  // GIVEN a run plan that records the flight
  RunPlan p = plan();
  p.record_path = "/tmp/flight.mcap";
  // WHEN the supervisor lays out its processes
  Supervisor s(manifest(), p);
  // THEN the last one is the recorder, started with the services like any process
  ASSERT_EQ(s.processes().size(), 5u);
  EXPECT_EQ(s.processes()[4].label, "ground/record");
  EXPECT_EQ(s.processes()[4].argv,
            (std::vector<std::string>{"/opt/coopnav/bin/coopnav", "record", "--out", "/tmp/flight.mcap",
                                      "--domain", "7", "--scenario", "/data/scenario.yaml", "--clock",
                                      "sim:scenario:4:1700000000000000000", "--until", "101.000000"}));
  EXPECT_EQ(of_kind(s.tick(at(0.0, 100.0)), Action::Kind::start),
            (Ids{kChiefGnss, kChiefEstimator, kDeputy1, 4}));
  // AND without a record path there is none
  EXPECT_EQ(Supervisor(manifest(), plan()).processes().size(), 4u);
}

TEST(Supervisor, TheSummaryListsEveryProcessAndTheRejectedRequests) {
  // GIVEN a run in which deputy1 crashed once and came back, a request was rejected, then a stop
  Supervisor s = running();
  s.exited(kDeputy1, ExitStatus::killed(SIGKILL), at(10.0, 101.0));
  s.tick(at(15.0, 104.0));
  s.control("add nobody", at(15.5, 104.5));
  s.stop(at(16.0, 106.0));
  for (std::size_t p : {kChiefGnss, kChiefEstimator, kDeputy1})
    s.exited(p, ExitStatus::exited(0), at(16.5, 106.2));
  // WHEN the run is done
  ASSERT_TRUE(s.done());
  // THEN the summary has one line per process, deputy2 never started, and the launcher exits 0
  EXPECT_EQ(s.summary(), (Lines{"summary of test-swarm", "  1 control requests rejected",
                                "  chief/gnss             starts 1 crashes 0 last exit 0",
                                "  chief/estimator        starts 1 crashes 0 last exit 0",
                                "  deputy1/gnss           starts 2 crashes 1 last exit 0",
                                "  deputy2/gnss           starts 0 crashes 0 last never started"}));
  EXPECT_EQ(s.exit_code(), 0);
  EXPECT_EQ(describe(ExitStatus::exited(3)), "exit 3");
}

TEST(Supervisor, TheRunIsDoneOnlyWhenNothingRunsAndNothingWaits) {
  // GIVEN a running swarm whose deputy2 waits for 20 s
  Supervisor s = running();
  // WHEN every started process ends cleanly before 20 s
  for (std::size_t p : {kChiefGnss, kChiefEstimator, kDeputy1})
    s.exited(p, ExitStatus::exited(0), at(5.0, 101.0));
  // THEN it is not done until deputy2 has started and ended
  EXPECT_FALSE(s.done());
  EXPECT_EQ(of_kind(s.tick(at(18.0, 105.0)), Action::Kind::start), (Ids{kDeputy2}));
  EXPECT_FALSE(s.done());
  s.exited(kDeputy2, ExitStatus::exited(0), at(25.0, 107.0));
  EXPECT_TRUE(s.done());
}

}  // namespace
}  // namespace coopnav::launch
