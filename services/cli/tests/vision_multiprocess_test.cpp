// The vision service across processes: the chief's sensors, GNSS (with the CDGNSS engine),
// estimator and vision services and one deputy's GNSS, each its own process. vision/los must come
// from detections in rendered frames: the vision service searches each frame where the deputy's
// cdgnss/baseline and the chief's nav/state put it, and the estimator fuses what it publishes.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <regex>
#include <string>
#include <thread>

#include "coopnav/testing/processes.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::ProcessGroup;

const std::string kCoopnav = COOPNAV_EXE;
const std::string kScenario = std::string(COOPNAV_SOURCE_DIR) + "/sim/scenarios/paper/mu0_dchi70_r100.yaml";
constexpr double kRate = 4.0;  // simulated seconds per wall second
constexpr double kDuration_s = 40.0;

TEST(VisionMultiProcess, LosComesFromDetectionsAndIsFused) {
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  const int domain = 191;
  const std::int64_t anchor_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count() +
      3'000'000'000;
  const std::string clock = "sim:scenario:4:" + std::to_string(anchor_ns);
  auto service = [&](const std::string& name, const std::string& vehicle, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{kCoopnav, name, "--vehicle", vehicle, "--domain", std::to_string(domain),
                                  "--dds", "cyclone", "--scenario", kScenario, "--clock", clock,
                                  "--duration", std::to_string(kDuration_s)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  ProcessGroup group;
  auto& sensors = group.start(service("sensors", "chief"), "chief/sensors");
  auto& gnss = group.start(service("gnss", "chief", {"--cdgnss"}), "chief/gnss");
  auto& vision = group.start(service("vision", "chief"), "chief/vision");
  auto& estimator = group.start(service("estimator", "chief"), "chief/estimator");
  auto& deputy = group.start(service("gnss", "deputy1"), "deputy1/gnss");
  const auto wall_left = std::chrono::seconds(static_cast<int>(kDuration_s / kRate) + 40);
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy}) EXPECT_EQ(p->wait_exit(wall_left), 0) << group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << group.report();

  ASSERT_TRUE(vision.wait_for_line("LOS from rendered frames (detector)", 1s)) << vision.output();
  // "vision: chief done: deputy1 N LOS ...; camera: F frames, D detected, pixel error RMS R px"
  const std::regex done(R"(deputy1 (\d+) LOS.*camera: (\d+) frames, (\d+) detected, pixel error RMS ([0-9.]+) px)");
  std::smatch m;
  const std::string out = vision.output();
  ASSERT_TRUE(std::regex_search(out, m, done)) << out;
  const int published = std::stoi(m[1]), frames = std::stoi(m[2]), detected = std::stoi(m[3]);
  const double rms_px = std::stod(m[4]);
  EXPECT_GE(frames, 20) << out;              // 1 Hz epochs with a baseline and a nav/state
  EXPECT_GE(detected, frames - 2) << out;    // the deputy is found in (nearly) every frame
  EXPECT_EQ(published, detected) << out;     // what is published is what was detected
  EXPECT_LT(rms_px, 1.0) << out;             // against the rendered truth
  // The estimator fused the detections.
  const std::regex fused(R"(estimator: deputy deputy1 fused (\d+))");
  const std::string est = estimator.output();
  ASSERT_TRUE(std::regex_search(est, m, fused)) << est;
  EXPECT_GE(std::stoi(m[1]), published / 2) << est;
}

}  // namespace
