// The live swarm under faults, every service its own process (Cyclone DDS chief, Fast DDS
// deputies, so that every stream crosses vendors):
//  - vision and estimator SIGKILLed and restarted mid-run: the other processes keep running
//    and their data keeps flowing; the estimator aligns afresh and converges again;
//  - a rogue participant on both vendors floods every topic with garbage, mismatched and
//    time-shifted samples and another vehicle's data: every service counts and rejects them,
//    nothing crashes, and the chief fuses its deputies as without it;
//  - the estimator stopped longer than the filter's IMU limit: it aligns again and navigates on;
//  - the live run's closing errors are close to the batch simulator's on the same scenario.
// All times below are simulated seconds since the scenario start.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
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

const std::string kCoopnav = coopnav::testing::LiveSwarm::kCoopnav;
const std::string kRogue = COOPNAV_ROGUE_EXE;
const std::string kScenario = coopnav::testing::LiveSwarm::kScenario;

using coopnav::testing::unix_now_ns;

// The number after "key": in a JSON line (or after "key " in a log line when `json` is false); nullopt when
// absent.
std::optional<double> number_after(const std::string& line, const std::string& key, bool json = true) {
  const std::string k = json ? "\"" + key + "\":" : key + " ";
  const auto p = line.find(k);
  if (p == std::string::npos) return std::nullopt;
  return std::stod(line.substr(p + k.size()));
}
double number_or(const std::string& line, const std::string& key, double fallback) {
  return number_after(line, key).value_or(fallback);
}

// One nav/state of the chief as the monitor's JSON shows it.
struct Nav {
  double t_s = 0;
  int n_deputies = 0;
  double heading_sigma_deg = 0, acc_sigma = 0, gyro_sigma = 0, heading_err_deg = 0;
  double imu_samples = 0;
  std::string line;
};

std::vector<Nav> chief_navs(const ChildProcess& monitor) {
  std::vector<Nav> out;
  for (const std::string& l : monitor.lines()) {
    if (l.find("\"event\":\"nav\"") == std::string::npos ||
        l.find("\"vehicle\":\"chief\"") == std::string::npos)
      continue;
    Nav n;
    n.t_s = number_or(l, "t_s", -1);
    n.n_deputies = static_cast<int>(number_or(l, "n_deputies", -1));
    const auto p = l.find("\"att_sigma_deg\":[");
    if (p != std::string::npos) {  // n, e, d tilt; d is heading
      const std::string v = l.substr(p + 17);
      n.heading_sigma_deg = std::stod(v.substr(v.find(',', v.find(',') + 1) + 1));
    }
    n.acc_sigma = number_or(l, "acc_bias_sigma_mps2", -1);
    n.gyro_sigma = number_or(l, "gyro_bias_sigma_radps", -1);
    n.heading_err_deg = number_or(l, "heading_err_deg", 0);
    n.imu_samples = number_or(l, "imu_samples", -1);
    n.line = l;
    out.push_back(n);
  }
  return out;
}

// The chief's cumulative baselines/LOS/fixes as the monitor's "traffic" lines show them.
struct Traffic {
  double t_s = 0, baselines = 0, los = 0, fixes = 0, nav_states = 0;
};
std::vector<Traffic> traffic_of(const ChildProcess& monitor, const std::string& vehicle) {
  std::vector<Traffic> out;
  for (const std::string& l : monitor.lines()) {
    if (l.find("\"event\":\"traffic\"") == std::string::npos ||
        l.find("\"vehicle\":\"" + vehicle + "\"") == std::string::npos)
      continue;
    out.push_back({number_or(l, "t_s", -1), number_or(l, "baselines", 0), number_or(l, "los", 0),
                   number_or(l, "fixes", 0), number_or(l, "nav_states", 0)});
  }
  return out;
}
// The last traffic sample at or before t_s.
Traffic traffic_at(const std::vector<Traffic>& v, double t_s) {
  Traffic best;
  for (const Traffic& t : v)
    if (t.t_s <= t_s) best = t;
  return best;
}

using Swarm = coopnav::testing::LiveSwarm;

class SwarmRobustness : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why)) {
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
    }
  }
};

// ------------------------------------------------------------------ restarts

// Vision killed at 25 s, restarted at 31 s; estimator killed at 45 s, restarted at 50 s.
TEST_F(SwarmRobustness, VisionAndEstimatorRestartMixedVendors) {
  Swarm s(192, 4.0, 100.0, 4.0);
  auto& monitor = s.start_monitor();
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief", {"--cdgnss"});
  auto* vision = &s.start("vision", "chief");
  auto* estimator = &s.start("estimator", "chief");
  auto& deputy1 = s.start("gnss", "deputy1");
  auto& deputy2 = s.start("gnss", "deputy2");
  auto others_running = [&](const char* when, std::vector<ChildProcess*> list) {
    for (ChildProcess* p : list)
      EXPECT_TRUE(p->running()) << p->name() << " not running " << when << "\n" << s.group.report();
  };

  s.wait_until_sim(25.0);
  vision->signal(SIGKILL);
  EXPECT_EQ(vision->wait_exit(5s), 128 + SIGKILL);
  s.wait_until_sim(31.0);
  others_running("while vision was down", {&monitor, &sensors, &gnss, estimator, &deputy1, &deputy2});
  vision = &s.start("vision", "chief", {}, "chief/vision again");

  s.wait_until_sim(45.0);
  estimator->signal(SIGKILL);
  EXPECT_EQ(estimator->wait_exit(5s), 128 + SIGKILL);
  s.wait_until_sim(50.0);
  others_running("while the estimator was down", {&monitor, &sensors, &gnss, vision, &deputy1, &deputy2});
  estimator = &s.start("estimator", "chief", {}, "chief/estimator again");

  for (ChildProcess* p : {&sensors, &gnss, vision, &deputy1, &deputy2, &monitor})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(25)), 0) << p->name() << "\n" << s.group.report();
  EXPECT_EQ(estimator->wait_exit(20s), 0) << s.group.report();

  const std::vector<Nav> navs = chief_navs(monitor);
  auto in = [&](double from, double to) {
    std::vector<Nav> v;
    for (const Nav& n : navs)
      if (n.t_s >= from && n.t_s <= to) v.push_back(n);
    return v;
  };
  // Vision down (25-31 s): nav/state keeps coming at 2 Hz; no deputy is fused from 28 s on
  // (no LOS); the baselines keep flowing. Back with both deputies once vision returns.
  const auto vision_down = in(28.0, 31.0);
  EXPECT_GE(vision_down.size(), 5u) << monitor.output();
  for (const Nav& n : vision_down) EXPECT_EQ(n.n_deputies, 0) << n.line;
  const auto chief_traffic = traffic_of(monitor, "chief");
  // Flowing, not a rate: the monitor samples traffic once per interval and the engine's epochs
  // arrive with scheduling jitter on a loaded machine, so at least 2 per deputy in the window.
  EXPECT_GE(traffic_at(chief_traffic, 31.0).baselines - traffic_at(chief_traffic, 26.0).baselines, 2 * 2.0)
      << monitor.output();
  const auto vision_back = in(39.0, 44.0);
  EXPECT_GE(vision_back.size(), 8u) << monitor.output();
  for (const Nav& n : vision_back) EXPECT_EQ(n.n_deputies, 2) << n.line;

  // Estimator down (45-50 s): no nav/state, while baselines and LOS keep flowing.
  EXPECT_TRUE(in(46.0, 50.0).empty()) << monitor.output();
  EXPECT_GE(traffic_at(chief_traffic, 50.0).baselines - traffic_at(chief_traffic, 46.0).baselines, 2 * 2.0)
      << monitor.output();
  EXPECT_GE(traffic_at(chief_traffic, 50.0).los - traffic_at(chief_traffic, 46.0).los, 2 * 2.0)
      << monitor.output();
  EXPECT_GE(traffic_at(traffic_of(monitor, "deputy1"), 50.0).fixes -
                traffic_at(traffic_of(monitor, "deputy1"), 46.0).fixes,
            3.0);

  // The restarted estimator aligned afresh (from the truth at its start, covariance reset)
  // and converged again: sigmas back up at the restart, down again at the end, and the
  // heading error (2 deg magnetometer bias without the deputies) small again.
  const auto aligned = estimator->wait_for_line("estimator: aligned at t=", 1ms);
  ASSERT_TRUE(aligned) << estimator->output();
  EXPECT_GE(std::stod(aligned->substr(aligned->find("t=") + 2)), 49.0) << *aligned;
  const auto before = in(40.0, 45.0), after = in(50.0, 60.0), end = in(90.0, 100.0);
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(after.empty());
  ASSERT_GE(end.size(), 10u) << monitor.output();
  for (const Nav* n : {&before.back(), &after.front(), &end.front(), &end.back()})
    std::printf("%s\n", n->line.c_str());
  EXPECT_LT(after.front().imu_samples, before.back().imu_samples) << "a fresh filter counts from 0\n"
                                                                  << after.front().line;
  EXPECT_GT(after.front().heading_sigma_deg, 3.0 * before.back().heading_sigma_deg)
      << after.front().line << "\n"
      << before.back().line;
  EXPECT_GT(after.front().acc_sigma, 3.0 * before.back().acc_sigma) << after.front().line << "\n"
                                                                    << before.back().line;
  for (const Nav& n : end) {
    EXPECT_EQ(n.n_deputies, 2) << n.line;
    EXPECT_LT(n.heading_sigma_deg, 0.3 * after.front().heading_sigma_deg) << n.line;
    EXPECT_LT(n.acc_sigma, 0.5 * after.front().acc_sigma) << n.line;
    EXPECT_LT(std::abs(n.heading_err_deg), 0.3) << n.line;
  }
  EXPECT_EQ(estimator->count_lines("evaluate: summary coop"), 1u) << estimator->output();
}

// ------------------------------------------------------------------ stalled estimator

// The estimator's process stopped (SIGSTOP) for 2 s of wall time at 10x: 20 s of IMU samples
// pass and are lost (best effort, a DDS history of 64 samples, the bus's 10 s age limit), and
// the gap exceeds the filter's 5 s limit. Before, the filter refused every later sample and its state froze;
// now it aligns again, from sim/truth here as at its start, and navigates on.
TEST_F(SwarmRobustness, EstimatorStalledBeyondTheImuLimitAlignsAgain) {
  Swarm s(174, 10.0, 90.0, 3.0);
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief");
  auto& estimator = s.start("estimator", "chief");
  s.wait_until_sim(25.0);
  ASSERT_TRUE(estimator.wait_for_line("estimator: aligned at t=", 1ms)) << s.group.report();
  estimator.signal(SIGSTOP);
  std::this_thread::sleep_for(2s);
  estimator.signal(SIGCONT);
  for (ChildProcess* p : {&sensors, &gnss})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(20)), 0) << p->name() << "\n" << s.group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << s.group.report();

  const auto gap = estimator.wait_for_line("estimator: IMU gap of ", 1ms);
  ASSERT_TRUE(gap) << estimator.output();
  std::printf("%s\n", gap->c_str());
  EXPECT_GT(std::stod(gap->substr(gap->find("gap of ") + 7)), 5.0) << *gap;
  std::vector<double> aligned_at;
  for (const std::string& l : estimator.lines())
    if (l.rfind("estimator: aligned at t=", 0) == 0)
      aligned_at.push_back(std::stod(l.substr(l.find("t=") + 2)));
  ASSERT_EQ(aligned_at.size(), 2u) << estimator.output();
  EXPECT_GT(aligned_at[1], 25.0);
  EXPECT_LT(aligned_at[1], 60.0);
  // It navigates on to the end: nav/state at 2 Hz up to 90 s, and a closing summary with errors.
  const auto done = estimator.wait_for_line("estimator: done: ", 1ms);
  ASSERT_TRUE(done) << estimator.output();
  EXPECT_GT(std::stod(done->substr(done->find("done: ") + 6)), 2.0 * (90.0 - aligned_at[1]) - 10.0) << *done;
  EXPECT_NE(done->find(" 1 alignments after an IMU gap"), std::string::npos) << *done;
  const auto summary = estimator.wait_for_line("evaluate: summary coop", 1ms);
  ASSERT_TRUE(summary) << estimator.output();
  const auto rms = coopnav::testing::rms_of(*summary);
  ASSERT_TRUE(rms) << *summary;
  std::printf("%s\n", summary->c_str());
  // Pitch and roll held by the re-aligned filter (it restarts from one draw of the initial
  // covariance, 1.1 deg per tilt axis, and has GNSS alone to converge on in 30 s).
  EXPECT_LT(rms->att[1], 1.5) << *summary;
  EXPECT_LT(rms->att[2], 1.5) << *summary;
}

// ------------------------------------------------------------------ rogue

// The count after `reason ` on the bus's closing line for `topic` in a process's log; 0 when absent.
double closing_count(const ChildProcess& p, const std::string& topic, const std::string& reason) {
  const std::string out = p.output();
  const auto at = out.find("closing: " + topic + " ");
  if (at == std::string::npos) return 0;
  const std::string line = out.substr(at, out.find('\n', at) - at);
  return number_after(line, reason, false).value_or(0);
}

TEST_F(SwarmRobustness, RoguePublisherIsCountedAndRejectedMixedVendors) {
  Swarm s(193, 4.0, 60.0, 4.0);
  auto& monitor = s.start_monitor();
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief", {"--cdgnss"});
  auto& vision = s.start("vision", "chief");
  auto& estimator = s.start("estimator", "chief");
  auto& deputy1 = s.start("gnss", "deputy1");
  auto& deputy2 = s.start("gnss", "deputy2");
  // On both vendors; the mismatched and time-shifted samples claim to be the chief.
  auto& rogue =
      s.group.start({kRogue, "--domain", std::to_string(s.domain), "--dds", "both", "--scenario", kScenario,
                     "--clock", s.clock, "--from", "20", "--until", "40", "--impersonate", "chief"},
                    "rogue");

  EXPECT_EQ(rogue.wait_exit(s.wall_until_end(10)), 0) << rogue.output();
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy1, &deputy2, &monitor})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(25)), 0) << p->name() << "\n" << s.group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << s.group.report();
  const auto sent = rogue.wait_for_line("rogue: sent", 1ms);
  ASSERT_TRUE(sent) << rogue.output();
  std::printf("%s\n", sent->c_str());
  for (const char* kind : {"garbage", "wrong_type", "mismatched", "future", "past", "foreign"})
    EXPECT_GT(number_after(*sent, kind, false).value_or(0), 100) << kind << ": " << *sent;

  // Each service's bus rejected every kind on every topic it reads (its closing log line).
  struct Reads {
    ChildProcess* p;
    std::vector<std::string> topics;
  };
  const std::vector<Reads> reads = {{&estimator,
                                     {"coopnav/imu", "coopnav/mag", "coopnav/gnss/raw",
                                      "coopnav/cdgnss/baseline", "coopnav/vision/los", "coopnav/sim/truth"}},
                                    {&vision, {"coopnav/cdgnss/baseline"}},
                                    {&monitor,
                                     {"coopnav/gnss/fix", "coopnav/cdgnss/baseline", "coopnav/vision/los",
                                      "coopnav/nav/state", "coopnav/sim/truth"}}};
  for (const Reads& r : reads) {
    for (const std::string& topic : r.topics) {
      for (const char* reason :
           {"unparsable", "wrong_type", "inconsistent_envelope", "from_future", "too_old"})
        EXPECT_GT(closing_count(*r.p, topic, reason), 0)
            << r.p->name() << " " << topic << " " << reason << "\n"
            << r.p->output();
    }
  }
  // The chief's CDGNSS side reads the deputies' GNSS data (gnss/fix or gnss/raw).
  for (const char* reason : {"unparsable", "wrong_type", "inconsistent_envelope", "from_future", "too_old"})
    EXPECT_GT(
        closing_count(gnss, "coopnav/gnss/fix", reason) + closing_count(gnss, "coopnav/gnss/raw", reason), 0)
        << reason << "\n"
        << gnss.output();

  // In nav/state: nothing rejected before the rogue; afterwards every reason counted, and
  // the rogue's well-formed samples refused as another vehicle's.
  const std::vector<Nav> navs = chief_navs(monitor);
  ASSERT_FALSE(navs.empty()) << monitor.output();
  const Nav* quiet = nullptr;
  const Nav* last = &navs.back();
  for (const Nav& n : navs)
    if (n.t_s < 19.0) quiet = &n;
  ASSERT_NE(quiet, nullptr) << monitor.output();
  std::printf("last chief nav/state: %s\n", last->line.c_str());
  for (const char* key : {"bus/unparsable", "bus/wrong_type", "bus/inconsistent_envelope", "bus/from_future",
                          "bus/too_old", "input/wrong_vehicle"}) {
    EXPECT_FALSE(number_after(quiet->line, key)) << key << ": " << quiet->line;
    EXPECT_GT(number_after(last->line, key).value_or(0), 0) << key << ": " << last->line;
  }
  EXPECT_EQ(number_after(last->line, "input/stale_imu").value_or(0),
            number_after(quiet->line, "input/stale_imu").value_or(0))
      << "the rogue made good IMU samples look stale\n"
      << last->line;

  // No good data lost under the flood (22-40 s): both deputies in every nav/state, each
  // fused at the cooperative rate (1 Hz; at most one epoch short to the chi-square gate or
  // a window edge), every IMU sample (200 Hz) propagated.
  const Nav* a = nullptr;
  const Nav* b = nullptr;
  for (const Nav& n : navs) {
    if (n.t_s >= 22.0 && n.t_s <= 40.0) {
      EXPECT_EQ(n.n_deputies, 2) << n.line;
      if (!a) a = &n;
      b = &n;
    }
  }
  ASSERT_TRUE(a && b && b->t_s - a->t_s > 15.0) << monitor.output();
  const double span_s = b->t_s - a->t_s;
  for (const char* d : {"deputy1", "deputy2"}) {
    const double fused = number_or(b->line, d, 0) - number_or(a->line, d, 0);
    EXPECT_GE(fused, std::floor(span_s) - 1.0) << d << " over " << span_s << " s\n"
                                               << a->line << "\n"
                                               << b->line;
  }
  EXPECT_GE(b->imu_samples - a->imu_samples, span_s * 200.0 - 2.0) << a->line << "\n" << b->line;
  // Nobody good was reported leaving.
  for (const std::string& l : monitor.lines()) {
    if (l.find("\"event\":\"peer\"") == std::string::npos ||
        l.find("\"change\":\"left\"") == std::string::npos)
      continue;
    const double t = number_or(l, "t_s", -1);
    if (l.find("\"vehicle\":\"rogue\"") == std::string::npos && t < s.duration_s - 1.0) ADD_FAILURE() << l;
  }
}

// ------------------------------------------------------------------ live vs batch

using coopnav::testing::Rms;
using coopnav::testing::rms_of;

// The live demo's scenario shortened to kAccuracyDuration_s, live at 5x and in the batch
// simulator with the same seed. Both see the same noise streams (every process draws them
// from the scenario and seed) and the live estimator aligns from the first sim/truth (at
// t = 0 when the processes are up before the run's start, as here with a 6 s lead) with the
// batch runner's draw, so they differ only by timing: the live filter fuses cooperative
// pairs late from its history (after the pairing and association waits) in batches that
// follow wall-clock scheduling, and may miss an epoch or an IMU sample under load. Measured
// differences are a few per cent; the tolerance per axis is 25 % of the batch RMS plus a
// floor (attitude 0.005 deg, accelerometer bias 2e-4 m/s^2, gyro bias 2e-6 rad/s), about
// what a handful of lost cooperative epochs move a 150 s run. Live cooperation must also
// remove the magnetometer's heading bias as in the batch run (coop heading RMS below a
// fifth of the no-cooperation value).
constexpr double kAccuracyDuration_s = 150.0;

TEST_F(SwarmRobustness, LiveMatchesBatchMixedVendors) {
  // The batch run first (one realisation, the scenario's seed), so that it does not take
  // the live run's CPU.
  const std::string out_dir = ::testing::TempDir() + "/swarm_accuracy_batch";
  ChildProcess batch({kCoopnav, "sim", "--scenario", kScenario, "--fidelity", "full", "--runs", "1",
                      "--threads", "1", "--duration", std::to_string(kAccuracyDuration_s), "--out", out_dir},
                     "batch");
  ASSERT_EQ(batch.wait_exit(60s), 0) << batch.output();
  // 5x, not faster: the IMU topic is best-effort, and at 10x (2000 samples per wall second) a
  // chief starved for half a wall second beside stress-ng lost a 5 s stretch of samples and
  // aligned again, which is right for the filter and wrong for this comparison.
  Swarm s(194, 5.0, kAccuracyDuration_s, 6.0);
  auto& sensors = s.start("sensors", "chief");
  auto& gnss = s.start("gnss", "chief", {"--cdgnss"});
  auto& vision = s.start("vision", "chief");
  auto& estimator = s.start("estimator", "chief");
  auto& deputy1 = s.start("gnss", "deputy1");
  auto& deputy2 = s.start("gnss", "deputy2");
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy1, &deputy2})
    EXPECT_EQ(p->wait_exit(s.wall_until_end(25)), 0) << p->name() << "\n" << s.group.report();
  ASSERT_EQ(estimator.wait_exit(20s), 0) << s.group.report();

  auto summary = [](ChildProcess& p, const std::string& prefix) -> std::optional<Rms> {
    const auto l = p.wait_for_line(prefix, 1ms);
    return l ? rms_of(*l) : std::nullopt;
  };
  const auto live = summary(estimator, "evaluate: summary coop");
  const auto live_nocoop = summary(estimator, "evaluate: summary nocoop");
  const auto ref = summary(batch, "  coop ");
  const auto ref_nocoop = summary(batch, "  nocoop ");
  ASSERT_TRUE(live && live_nocoop) << estimator.output();
  ASSERT_TRUE(ref && ref_nocoop) << batch.output();
  std::printf("live  coop acc %.2e %.2e %.2e gyro %.2e %.2e %.2e att %.3f %.3f %.3f\n", live->acc[0],
              live->acc[1], live->acc[2], live->gyro[0], live->gyro[1], live->gyro[2], live->att[0],
              live->att[1], live->att[2]);
  std::printf("batch coop acc %.2e %.2e %.2e gyro %.2e %.2e %.2e att %.3f %.3f %.3f\n", ref->acc[0],
              ref->acc[1], ref->acc[2], ref->gyro[0], ref->gyro[1], ref->gyro[2], ref->att[0], ref->att[1],
              ref->att[2]);
  for (const char* what : {"estimator: aligned at", "estimator: deputy", "evaluate: summary"}) {
    for (const std::string& l : estimator.lines())
      if (l.find(what) != std::string::npos) std::printf("%s\n", l.c_str());
  }
  // The comparison holds for a run that started on time (see above).
  const auto aligned = estimator.wait_for_line("estimator: aligned at t=", 1ms);
  ASSERT_TRUE(aligned) << estimator.output();
  EXPECT_LT(std::stod(aligned->substr(aligned->find("t=") + 2)), 1.0) << *aligned;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(live->att[i], ref->att[i], 0.25 * ref->att[i] + 0.005) << "attitude axis " << i;
    EXPECT_NEAR(live->acc[i], ref->acc[i], 0.25 * ref->acc[i] + 2e-4) << "accelerometer bias axis " << i;
    EXPECT_NEAR(live->gyro[i], ref->gyro[i], 0.25 * ref->gyro[i] + 2e-6) << "gyro bias axis " << i;
    EXPECT_NEAR(live_nocoop->att[i], ref_nocoop->att[i], 0.25 * ref_nocoop->att[i] + 0.005)
        << "no cooperation, attitude axis " << i;
  }
  EXPECT_LT(live->att[0], 0.2 * live_nocoop->att[0])
      << "heading: cooperation did not remove the magnetometer bias live";
  EXPECT_LT(ref->att[0], 0.2 * ref_nocoop->att[0])
      << "heading: cooperation did not remove the magnetometer bias in batch";
}

}  // namespace
