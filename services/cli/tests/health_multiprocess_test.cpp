// Health per service across processes, on loopback: a live swarm and `coopnav monitor --json`;
// the chief's sensors process is SIGKILLed while its estimator and gnss keep running, and the
// monitor reports that service (not its vehicle) gone within 2 s, while the vehicle's other
// services stay alive (ctest -R health).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <string>

#include "live_swarm.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::LiveSwarm;

TEST(HealthMultiProcess, AKilledServiceIsShownGoneWithinTwoSeconds) {
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  constexpr int kDomain = 194;
  LiveSwarm s(kDomain, 4.0, 60.0, 6.0);
  auto& monitor = s.start_monitor();
  auto& sensors = s.start("sensors", "chief");
  s.start("gnss", "chief", {"--cdgnss"});
  s.start("estimator", "chief");
  s.start("gnss", "deputy1");
  const std::string alive = R"("vehicle":"chief","service":"%s","change":"joined")";
  for (const char* service : {"sensors", "estimator", "gnss"}) {
    char key[128];
    std::snprintf(key, sizeof key, alive.c_str(), service);
    ASSERT_TRUE(monitor.wait_for_line(key, 90s)) << service << "\n" << s.group.report();
  }
  s.wait_until_sim(12.0);  // the swarm flying

  sensors.signal(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  const auto gone = monitor.wait_for_line(R"("vehicle":"chief","service":"sensors","change":"left")", 10s);
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  ASSERT_TRUE(gone) << monitor.output();
  std::printf("sensors reported gone %.2f s after SIGKILL: %s\n", after_s, gone->c_str());
  EXPECT_LT(after_s, 2.0) << *gone;
  // Its vehicle and its other services are not gone.
  EXPECT_EQ(monitor.count_lines(R"("vehicle":"chief","service":"estimator","change":"left")"), 0u);
  EXPECT_EQ(monitor.count_lines(R"("vehicle":"chief","service":"gnss","change":"left")"), 0u);
}

}  // namespace
