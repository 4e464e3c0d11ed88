// The web ground station across processes, on loopback: a live swarm (the paper's two-deputy
// case, chief on Cyclone DDS with sensors, gnss + CDGNSS, vision and estimator, deputies on
// Fast DDS, each service its own process) and `coopnav monitor --web 0`; headless Chromium
// (Debian's, driven by puppeteer-core: tests/js/web_station.cjs) opens the page, sees every
// vehicle in the table and points in the bias plots, SIGKILLs deputy2's gnss and measures in
// the page that its leave shows within 2 s, and saves a screenshot in this test's output folder
// (ctest -R web).
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <string>

#include "live_swarm.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::LiveSwarm;

const std::filesystem::path kJs = std::filesystem::path(COOPNAV_SOURCE_DIR) / "tests" / "js";
const std::filesystem::path kPage = std::filesystem::path(COOPNAV_DATA_DIR) / "web";

std::string skip_reason() {
  if (!std::filesystem::exists(kJs / "node_modules" / "puppeteer-core"))
    return kJs.string() + "/node_modules is absent (scripts/setup runs npm ci there)";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    return "node is not installed (scripts/setup installs nodejs)";
  if (!std::filesystem::exists("/usr/bin/chromium") && !std::filesystem::exists("/usr/lib/chromium/chromium"))
    return "chromium is not installed (scripts/setup installs Debian's)";
  if (!std::filesystem::exists(kPage / "vendor" / "uPlot.iife.min.js"))
    return kPage.string() + " has no uPlot (build after npm ci in tests/js)";
  return {};
}

TEST(WebMultiProcess, HeadlessChromiumSeesEveryVehicleADeputysLeaveWithin2sAndPlotsUpdating) {
  if (const std::string why = skip_reason(); !why.empty()) {
    std::printf("skipped: %s\n", why.c_str());
    GTEST_SKIP() << why;
  }
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  constexpr int kDomain = 194;
  LiveSwarm s(kDomain, 4.0, 120.0, 6.0);
  auto& monitor = s.group.start(
      {LiveSwarm::kCoopnav, "monitor", "--web", "0", "--domain", std::to_string(kDomain), "--dds", "cyclone",
       "--scenario", LiveSwarm::kScenario, "--clock", s.clock, "--interval", "5"},
      "monitor");
  const std::string prefix = "web station on ";
  const auto line = monitor.wait_for_line(prefix + "http://127.0.0.1:", 30s);
  ASSERT_TRUE(line) << monitor.output();
  const std::string url = line->substr(line->find(prefix) + prefix.size());
  s.start("sensors", "chief");
  s.start("gnss", "chief", {"--cdgnss"});
  s.start("vision", "chief");
  s.start("estimator", "chief");
  s.start("gnss", "deputy1");
  auto& deputy2 = s.start("gnss", "deputy2");

  const std::filesystem::path out = std::filesystem::path(COOPNAV_TEST_OUTPUT_DIR);
  std::filesystem::create_directories(out);
  const std::string shot = (out / "web-station.png").string();
  std::filesystem::remove(shot);
  auto& browser =
      s.group.start({"/usr/bin/env", "node", (kJs / "web_station.cjs").string(), url, "chief,deputy1,deputy2",
                     "deputy2", std::to_string(deputy2.pid()), shot, "120"},
                    "chromium");
  const auto rc = browser.wait_exit(150s);
  ASSERT_TRUE(rc) << s.group.report();
  std::printf("%s\n", browser.output().c_str());
  EXPECT_EQ(*rc, 0) << browser.output() << "\n" << monitor.output();
  EXPECT_TRUE(browser.wait_for_line("\"ok\":true", 1s)) << browser.output();
  EXPECT_TRUE(std::filesystem::exists(shot)) << shot;
  EXPECT_GT(std::filesystem::exists(shot) ? std::filesystem::file_size(shot) : 0, 10'000u);
  std::printf("screenshot: %s\n", shot.c_str());
  monitor.signal(SIGINT);
  EXPECT_EQ(monitor.wait_exit(30s), 0) << monitor.output();
  // The page's request was refused and counted under its reason id.
  EXPECT_TRUE(monitor.wait_for_line("station.client_message", 1s)) << monitor.output();
}

}  // namespace
