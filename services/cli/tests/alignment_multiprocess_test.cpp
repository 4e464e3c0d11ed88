// The live estimator aligning from its vehicle's own sensors (`coopnav estimator --align
// sensors`), every service its own process (Cyclone DDS chief, Fast DDS deputies) on the demo's
// scenario at 10x:
//  - with deputies: the heading comes from the cooperative fit of paired baselines and LOS (the
//    camera searching where the coarse, magnetometer-aligned nav/state points it), and the
//    closing errors against sim/truth stay close to those of the truth-initialised run;
//  - with deputies but no wait for paired LOS: a magnetometer heading, 2 deg off, that the
//    camera's reacquisition of the lost deputies corrects;
//  - without deputies: the heading comes from the magnetometer, within its stated sigma;
//  - without any gnss/fix: the estimator says why it waits and gives up at --align-timeout.
// All times below are simulated seconds since the scenario start.
#include <gtest/gtest.h>
#include <signal.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/testing/processes.hpp"
#include "live_swarm.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::ProcessGroup;

constexpr double kRate = 10.0;  // simulated seconds per wall second

// The number after `key ` in a log line; nullopt when absent.
std::optional<double> number_after(const std::string& line, const std::string& key) {
  const auto p = line.find(key + " ");
  if (p == std::string::npos) return std::nullopt;
  try {
    return std::stod(line.substr(p + key.size() + 1));
  } catch (...) {
    return std::nullopt;
  }
}

using coopnav::testing::Rms;  // att: heading, pitch, roll (deg)

std::optional<Rms> summary_of(const ChildProcess& estimator, const std::string& label) {
  for (const std::string& l : estimator.lines()) {
    if (l.find("evaluate: summary " + label + " ") == std::string::npos) continue;
    if (const auto r = coopnav::testing::rms_of(l)) return r;
  }
  return std::nullopt;
}

std::optional<std::string> line_with(const ChildProcess& p, const std::string& text) {
  for (const std::string& l : p.lines())
    if (l.find(text) != std::string::npos) return l;
  return std::nullopt;
}

// The demo's swarm at kRate.
struct Swarm : coopnav::testing::LiveSwarm {
  Swarm(int domain_id, double duration, double lead_wall_s)
      : LiveSwarm(domain_id, kRate, duration, lead_wall_s) {}
};

class SensorAlignment : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why)) {
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
    }
  }
};

// The whole swarm of the demo with the estimator given `align`; returns its closing summary.
struct SwarmRun {
  std::optional<Rms> coop, nocoop;
  std::vector<std::string> estimator_lines;
  std::string report;
};
SwarmRun run_swarm(int domain, double duration_s, const std::string& align,
                   std::vector<std::string> estimator_args = {}) {
  Swarm s(domain, duration_s, 6.0);
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief", {"--cdgnss"});
  auto& vision = s.start("vision", "chief");
  estimator_args.insert(estimator_args.begin(), {"--align", align});
  auto& estimator = s.start("estimator", "chief", estimator_args);
  auto& deputy1 = s.start("gnss", "deputy1");
  auto& deputy2 = s.start("gnss", "deputy2");
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy1, &deputy2})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(25)), 0) << p->name() << "\n" << s.group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << s.group.report();
  SwarmRun r{summary_of(estimator, "coop"), summary_of(estimator, "nocoop"), estimator.lines(),
             estimator.output()};
  for (const std::string& l : r.estimator_lines)
    if (l.find("estimator: align") != std::string::npos || l.find("summary") != std::string::npos)
      std::printf("%s %s\n", align.c_str(), l.c_str());
  return r;
}

// The demo's scenario, 120 s: first initialised from sim/truth (the reference), then from the
// chief's own sensors. The sensor alignment must take its heading from the cooperative fit
// (two deputies in view), start within 4 sigma and 0.2 deg of the true heading, and end with
// closing errors (RMS from 60 s) close to the reference: attitude within 0.02 deg or twice the
// reference per axis, bias RMS within 1.5x the reference plus 1e-3 m/s^2 and 5e-6 rad/s, and the
// heading, as with the reference, freed of the magnetometer's bias (below a fifth of the
// non-cooperative filter's heading RMS).
TEST_F(SensorAlignment, CooperativeHeadingAndFinalErrorsCloseToTheTruthStart) {
  constexpr double kDuration_s = 120.0;
  const SwarmRun ref = run_swarm(205, kDuration_s, "truth");
  ASSERT_TRUE(ref.coop && ref.nocoop) << ref.report;
  const SwarmRun run = run_swarm(206, kDuration_s, "sensors");
  ASSERT_TRUE(run.coop && run.nocoop) << run.report;

  std::optional<std::string> aligned, heading, error;
  for (const std::string& l : run.estimator_lines) {
    if (l.find("estimator: aligned at t=") == 0) aligned = l;
    if (l.find("estimator: alignment heading ") == 0) heading = l;
    if (l.find("evaluate: alignment error against sim/truth") == 0) error = l;
  }
  ASSERT_TRUE(aligned && heading && error) << run.report;
  EXPECT_NE(aligned->find("from sensors"), std::string::npos) << *aligned;
  EXPECT_NE(heading->find("from cooperative (deputy1 "), std::string::npos) << *heading;
  EXPECT_NE(heading->find("deputy2 "), std::string::npos) << *heading;
  const double t_aligned = std::stod(aligned->substr(aligned->find("t=") + 2));
  EXPECT_LT(t_aligned, 45.0) << *aligned;
  const auto sigma_deg = number_after(*heading, "sigma");
  const auto heading_err_deg = number_after(*error, "heading");
  ASSERT_TRUE(sigma_deg && heading_err_deg) << *heading << "\n" << *error;
  EXPECT_GT(*sigma_deg, 0.0);
  EXPECT_LT(*sigma_deg, 0.2) << *heading;  // two deputies at 100 m: hundredths of a degree
  EXPECT_LT(std::abs(*heading_err_deg), 4.0 * *sigma_deg + 0.01) << *error;
  EXPECT_LT(std::abs(*heading_err_deg), 0.2) << *error;
  // Before the alignment the service said why it waited (the camera needs a first attitude).
  bool waited_for_pairs = false;
  for (const std::string& l : run.estimator_lines)
    if (l.find("estimator: aligning from sensors: waiting: ") == 0 &&
        l.find("vision/los") != std::string::npos)
      waited_for_pairs = true;
  EXPECT_TRUE(waited_for_pairs) << run.report;

  const Rms& a = *run.coop;
  const Rms& r = *ref.coop;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(a.att[i], std::max(2.0 * r.att[i], r.att[i] + 0.02)) << "attitude axis " << i;
    EXPECT_LT(a.acc[i], 1.5 * r.acc[i] + 1e-3) << "accelerometer bias axis " << i;
    EXPECT_LT(a.gyro[i], 1.5 * r.gyro[i] + 5e-6) << "gyro bias axis " << i;
  }
  EXPECT_LT(a.att[0], 0.2 * run.nocoop->att[0])
      << "heading: cooperation did not remove the magnetometer bias";
}

// A magnetometer start with deputies in view (--align-coop-wait 0: no wait for paired LOS): the
// heading is off by the compass's 2 deg bias while its covariance shrinks under the
// magnetometer updates, so the camera's first gates miss the deputies. Lost tracks search
// with a widened gate (vision::TrackerParams::lost_attitude_sigma_rad): the deputies are
// reacquired, fused, and the cooperative filter's heading is freed of the bias.
TEST_F(SensorAlignment, MagnetometerStartWithDeputiesIsCorrectedByTheCamera) {
  const SwarmRun run = run_swarm(209, 90.0, "sensors", {"--align-coop-wait", "0"});
  ASSERT_TRUE(run.coop && run.nocoop) << run.report;
  std::optional<std::string> heading;
  std::size_t fused[2] = {0, 0};
  for (const std::string& l : run.estimator_lines) {
    if (l.find("estimator: alignment heading ") == 0) heading = l;
    for (int d = 0; d < 2; ++d) {
      const std::string key = "estimator: deputy deputy" + std::to_string(d + 1) + " fused ";
      if (l.find(key) == 0) fused[d] = std::stoul(l.substr(key.size()));
    }
  }
  ASSERT_TRUE(heading) << run.report;
  EXPECT_NE(heading->find("from magnetometer ("), std::string::npos) << *heading;
  EXPECT_GT(fused[0], 40u) << run.report;  // about 80 cooperative epochs after the alignment
  EXPECT_GT(fused[1], 40u) << run.report;
  EXPECT_GT(run.nocoop->att[0], 0.5) << "the compass bias should remain without cooperation";
  EXPECT_LT(run.coop->att[0], 0.2 * run.nocoop->att[0])
      << "heading: the camera never corrected the magnetometer start";
}

// Chief alone (no deputy, no camera): the heading comes from the magnetometer, within 3 of its
// stated sigmas (the scenario's 2 deg compass bias against a 3 deg bias sigma), pitch and roll
// within 3 of theirs; the filter runs and closes with a summary.
TEST_F(SensorAlignment, MagnetometerHeadingWithoutDeputies) {
  Swarm s(207, 40.0, 5.0);
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief");
  auto& estimator = s.start("estimator", "chief", {"--align", "sensors"});
  for (ChildProcess* p : {&sensors, &gnss})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(20)), 0) << p->name() << "\n" << s.group.report();
  ASSERT_EQ(estimator.wait_exit(20s), 0) << s.group.report();
  const auto heading = line_with(estimator, "estimator: alignment heading ");
  const auto level = line_with(estimator, "estimator: alignment level ");
  const auto error = line_with(estimator, "evaluate: alignment error against sim/truth");
  ASSERT_TRUE(heading && level && error) << estimator.output();
  std::printf("%s\n%s\n%s\n", heading->c_str(), level->c_str(), error->c_str());
  EXPECT_NE(heading->find("from magnetometer ("), std::string::npos) << *heading;
  EXPECT_NE(heading->find("no paired cdgnss/baseline and vision/los epoch in the window"), std::string::npos)
      << *heading;
  const auto sigma = number_after(*heading, "sigma"), tilt_sigma = number_after(*level, "sigma");
  const auto herr = number_after(*error, "heading"), perr = number_after(*error, "pitch"),
             rerr = number_after(*error, "roll");
  ASSERT_TRUE(sigma && tilt_sigma && herr && perr && rerr) << *heading << "\n" << *level << "\n" << *error;
  EXPECT_GT(*sigma, 1.0);  // a magnetometer heading: degrees, the compass bias sigma included
  EXPECT_LT(std::abs(*herr), 3.0 * *sigma) << *error;
  EXPECT_GT(std::abs(*herr), 0.5) << "the scenario's 2 deg compass bias should show: " << *error;
  EXPECT_LT(std::abs(*perr), 3.0 * *tilt_sigma) << *error;
  EXPECT_LT(std::abs(*rerr), 3.0 * *tilt_sigma) << *error;
  EXPECT_TRUE(summary_of(estimator, "coop")) << estimator.output();
}

// No gnss service: the estimator says it waits for gnss/fix and gives up at --align-timeout
// (exit 3) instead of starting from nothing.
TEST_F(SensorAlignment, NoFixWaitsWithTheReasonAndTimesOut) {
  Swarm s(208, 60.0, 3.0);
  auto& sensors = s.start("sensors", "chief");
  auto& estimator = s.start("estimator", "chief", {"--align", "sensors", "--align-timeout", "20"});
  EXPECT_EQ(estimator.wait_exit(s.wall_until_end(20)), 3) << estimator.output();
  EXPECT_TRUE(line_with(estimator, "waiting: no gnss/fix of this vehicle yet")) << estimator.output();
  EXPECT_NE(estimator.output().find("alignment from sensors timed out after 20 s: no gnss/fix"),
            std::string::npos)
      << estimator.output();
  EXPECT_FALSE(line_with(estimator, "estimator: aligned at")) << estimator.output();
  sensors.signal(SIGTERM);
  sensors.wait_exit(10s);
}

}  // namespace
