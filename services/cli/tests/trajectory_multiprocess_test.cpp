// Nothing lost on disk: `coopnav estimator --trajectory` as a real process in a live chief
// (sensors, gnss, estimator, each its own process) and a listener that notes when every
// nav/state arrived:
//  - SIGKILL while it writes a TUM trajectory: every nav/state published up to one second before
//    the kill is in the file, and no line is cut; the restarted estimator appends to the same
//    file in the same frame;
//  - the disk full (/dev/full) or a file size limit (prlimit): the error is logged, counted on
//    vehicle/status under its reason id with the service degraded, and the estimator flies on.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/testing/processes.hpp"
#include "live_swarm.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::unix_now_ns;
using Swarm = coopnav::testing::LiveSwarm;
namespace fs = std::filesystem;

const std::string kListener = COOPNAV_LISTENER_EXE;

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The TUM records' stamps (integer ns from "s.nnnnnnnnn"); fails on a line that is not 8 columns.
std::vector<std::int64_t> tum_stamps(const std::vector<std::string>& lines) {
  std::vector<std::int64_t> out;
  for (const std::string& l : lines) {
    if (l.empty() || l[0] == '#') continue;
    std::istringstream in(l);
    std::string t;
    double v[7];
    in >> t;
    for (double& x : v) in >> x;
    EXPECT_TRUE(in && (in >> std::ws).eof() && t.find('.') == t.size() - 10)
        << "a cut or bad line: '" << l << "'";
    if (t.find('.') == std::string::npos) continue;
    out.push_back(std::stoll(t.substr(0, t.find('.'))) * 1'000'000'000 +
                  std::stoll(t.substr(t.find('.') + 1)));
  }
  return out;
}

// NAV lines of the listener: stamp -> arrival (unix ns).
std::map<std::int64_t, std::int64_t> nav_arrivals(const ChildProcess& listener) {
  std::map<std::int64_t, std::int64_t> out;
  for (const std::string& l : listener.lines()) {
    long long t = 0, at = 0;
    if (std::sscanf(l.c_str(), "NAV chief %lld %lld", &t, &at) == 2) out.emplace(t, at);
  }
  return out;
}

bool wait_for_records(const fs::path& p, std::size_t n, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(p) && tum_stamps(lines_of(p)).size() >= n) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

// The listener has no scenario: its clock names the scenario's start ("start: {gps_week: W, tow_s: S}").
std::string listener_clock(const Swarm& s) {
  std::ifstream in(Swarm::kScenario);
  int week = -1;
  double tow = -1;
  for (std::string l; std::getline(in, l);)
    if (std::sscanf(l.c_str(), "start: {gps_week: %d, tow_s: %lf}", &week, &tow) == 2) break;
  EXPECT_GE(week, 0) << Swarm::kScenario;
  const long long start_ns = (week * 604800LL + static_cast<long long>(tow)) * 1'000'000'000LL;
  std::string c = s.clock;
  return c.replace(c.find("scenario"), 8, std::to_string(start_ns));
}

class TrajectoryOnDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why))
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  }
  ChildProcess& listener(Swarm& s) {
    return s.group.start({kListener, "--domain", std::to_string(s.domain), "--dds", s.chief_dds, "--clock",
                          listener_clock(s), "--seconds", "300", "--print-nav"},
                         "listener");
  }
};

TEST_F(TrajectoryOnDisk, KilledEstimatorLosesAtMostTheLastSecondAndItsRestartAppends) {
  const fs::path path = fs::temp_directory_path() / ("coopnav_killed_" + std::to_string(::getpid()) + ".tum");
  fs::remove(path);
  Swarm s(186, 2.0, 120.0, 3.0);  // 4 nav/state per wall second
  auto& l = listener(s);
  ASSERT_TRUE(l.wait_for_line("READY", 30s)) << l.output();
  s.start("sensors", "chief");
  s.start("gnss", "chief");
  auto* estimator = &s.start("estimator", "chief", {"--trajectory", path.string()});
  ASSERT_TRUE(wait_for_records(path, 40, 90s)) << s.group.report();

  const std::int64_t kill_ns = unix_now_ns();
  estimator->signal(SIGKILL);
  ASSERT_TRUE(estimator->wait_exit(20s));
  const auto first_run = lines_of(path);
  const auto stamps = tum_stamps(first_run);
  const std::set<std::int64_t> on_disk(stamps.begin(), stamps.end());
  const auto arrived = nav_arrivals(l);
  std::size_t before_last_second = 0, in_last_second = 0, in_last_second_on_disk = 0;
  for (const auto& [t, at] : arrived) {
    if (at <= kill_ns - 1'000'000'000) {
      ++before_last_second;
      EXPECT_TRUE(on_disk.count(t)) << "nav/state " << t << " published " << (kill_ns - at) * 1e-9
                                    << " s before the kill is not in the file";
    } else if (at <= kill_ns) {
      ++in_last_second;
      in_last_second_on_disk += on_disk.count(t);
    }
  }
  std::printf(
      "killed after %zu records: %zu nav/state arrived before the last second (all required on disk), "
      "%zu in the last second (%zu of them on disk)\n",
      stamps.size(), before_last_second, in_last_second, in_last_second_on_disk);
  EXPECT_GE(before_last_second, 30u);

  // The restart appends to the same file, in the same frame.
  estimator = &s.start("estimator", "chief", {"--trajectory", path.string()}, "chief/estimator again");
  ASSERT_TRUE(estimator->wait_for_line("appended after", 60s)) << estimator->output();
  ASSERT_TRUE(wait_for_records(path, stamps.size() + 20, 90s)) << s.group.report();
  estimator->signal(SIGTERM);
  EXPECT_EQ(estimator->wait_exit(30s), 0) << estimator->output();
  const auto both = lines_of(path);
  ASSERT_GE(both.size(), first_run.size());
  for (std::size_t i = 0; i + 1 < first_run.size(); ++i) EXPECT_EQ(both[i], first_run[i]) << i;  // untouched
  std::size_t origins = 0, markers = 0;
  for (const std::string& line : both) {
    origins += line.find("origin_lat_deg=") != std::string::npos;
    markers += line == "# appended after a restart";
  }
  EXPECT_EQ(origins, 1u);
  EXPECT_EQ(markers, 1u);
  const auto all = tum_stamps(both);
  EXPECT_GE(all.size(), stamps.size() + 20);
  EXPECT_GT(all.back(), stamps.back());
  fs::remove(path);
}

// /dev/full and a 4 KiB file size limit: reported, counted, the service flying on.
TEST_F(TrajectoryOnDisk, WriteErrorsAreReportedAndTheEstimatorFliesOn) {
  const fs::path limited =
      fs::temp_directory_path() / ("coopnav_limited_" + std::to_string(::getpid()) + ".csv");
  fs::remove(limited);
  struct Case {
    std::string path, error;
    std::vector<std::string> prefix;
  };
  const Case cases[] = {{"/dev/full", "No space left on device", {}},
                        {limited.string(), "File too large", {"/usr/bin/prlimit", "--fsize=4096", "--"}}};
  int domain = 187;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    Swarm s(domain++, 4.0, 80.0, 3.0);
    auto& l = listener(s);
    ASSERT_TRUE(l.wait_for_line("READY", 30s)) << l.output();
    s.start("sensors", "chief");
    s.start("gnss", "chief");
    std::vector<std::string> argv = c.prefix;
    for (const std::string& a : s.service("estimator", "chief", {"--trajectory", c.path})) argv.push_back(a);
    auto& estimator = s.group.start(argv, "chief/estimator");
    const std::string message = "trajectory " + c.path + ": " + c.error;
    const auto status = l.wait_for_line("| " + message, 120s);
    ASSERT_TRUE(status) << s.group.report();
    EXPECT_EQ(status->rfind("STATUS chief estimator 3 ", 0), 0u) << *status;  // degraded
    const auto reasons = l.wait_for_line("estimator.trajectory_write_failed=", 30s);
    ASSERT_TRUE(reasons) << l.output();
    // It flies on: nav/state keeps coming after the failure was reported, and it ends normally.
    const std::size_t navs_at_failure = nav_arrivals(l).size();
    const auto end = std::chrono::steady_clock::now() + 60s;
    while (nav_arrivals(l).size() < navs_at_failure + 20 && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(100ms);
    EXPECT_GE(nav_arrivals(l).size(), navs_at_failure + 20) << s.group.report();
    estimator.signal(SIGTERM);
    EXPECT_EQ(estimator.wait_exit(30s), 0) << estimator.output();
    EXPECT_NE(estimator.output().find(c.path + ": write failed: " + c.error), std::string::npos)
        << estimator.output();
    std::printf("%s\n%s\n", status->c_str(), reasons->c_str());
  }
  if (fs::exists(limited)) {
    EXPECT_LE(fs::file_size(limited), 4096u);
    fs::remove(limited);
  }
}

}  // namespace
