// The live swarm of the multi-process tests: the demo's scenario, every service its own
// process (Cyclone DDS chief, Fast DDS deputies by default) on one simulated clock that starts
// a little after the processes, so that they are up when it does. Needs COOPNAV_EXE and
// COOPNAV_SOURCE_DIR from the test target.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/testing/processes.hpp"

namespace coopnav::testing {

inline std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The RMS errors of an estimator summary line ("... acc bias RMS [a b c] m/s^2  gyro bias RMS
// [...] rad/s  att RMS [heading pitch roll] deg"), as the estimator and the batch runner print them.
struct Rms {
  std::array<double, 3> acc{}, gyro{}, att{};
};

// Three numbers after `label [` in a line; nullopt when absent.
inline std::optional<std::array<double, 3>> triple_after(const std::string& line, const std::string& label) {
  const auto p = line.find(label + " [");
  if (p == std::string::npos) return std::nullopt;
  std::array<double, 3> v{};
  if (std::sscanf(line.c_str() + p + label.size() + 2, "%lf %lf %lf", &v[0], &v[1], &v[2]) != 3)
    return std::nullopt;
  return v;
}

inline std::optional<Rms> rms_of(const std::string& line) {
  const auto a = triple_after(line, "acc bias RMS"), g = triple_after(line, "gyro bias RMS"),
             t = triple_after(line, "att RMS");
  if (!a || !g || !t) return std::nullopt;
  return Rms{*a, *g, *t};
}

struct LiveSwarm {
  inline static const std::string kCoopnav = COOPNAV_EXE;
  inline static const std::string kScenario =
      std::string(COOPNAV_SOURCE_DIR) + "/sim/scenarios/paper/mu0_dchi70_r100.yaml";

  ProcessGroup group;
  std::string clock;
  int domain;
  double rate;
  double duration_s;
  std::int64_t anchor_ns;
  std::string chief_dds = "cyclone", deputy_dds = "fastdds";

  // rate_x simulated seconds per wall second; the scenario starts lead_wall_s from now.
  LiveSwarm(int domain_id, double rate_x, double duration, double lead_wall_s)
      : domain(domain_id), rate(rate_x), duration_s(duration) {
    anchor_ns = unix_now_ns() + static_cast<std::int64_t>(lead_wall_s * 1e9);
    char r[16];
    std::snprintf(r, sizeof r, "%g", rate);
    clock = std::string("sim:scenario:") + r + ":" + std::to_string(anchor_ns);
  }
  std::vector<std::string> service(const std::string& name, const std::string& vehicle,
                                   std::vector<std::string> extra = {}) const {
    const std::string& dds = vehicle == "chief" ? chief_dds : deputy_dds;
    std::vector<std::string> argv{
        kCoopnav,     name,      "--vehicle", vehicle, "--domain",   std::to_string(domain),    "--dds", dds,
        "--scenario", kScenario, "--clock",   clock,   "--duration", std::to_string(duration_s)};
    // The estimator flies the cooperative filter only; the evaluator beside it scores it.
    if (name == "estimator") argv.push_back("--evaluate");
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  }
  ChildProcess& start(const std::string& name, const std::string& vehicle,
                      std::vector<std::string> extra = {}, const std::string& label = {}) {
    return group.start(service(name, vehicle, std::move(extra)),
                       label.empty() ? vehicle + "/" + name : label);
  }
  ChildProcess& start_monitor() {
    return group.start(
        {kCoopnav, "monitor", "--json", "--interval", "0.5", "--domain", std::to_string(domain), "--dds",
         chief_dds, "--scenario", kScenario, "--clock", clock, "--until", std::to_string(duration_s + 2)},
        "monitor");
  }
  // Sleeps until the shared clock reaches simulated time t_s.
  void wait_until_sim(double t_s) const {
    const std::int64_t wall_ns = anchor_ns + static_cast<std::int64_t>(t_s / rate * 1e9);
    const std::int64_t d = wall_ns - unix_now_ns();
    if (d > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(d));
  }
  // Wall time from now until the scenario's end, plus slack_s.
  std::chrono::milliseconds wall_until_end(double slack_s) const {
    const double left_s =
        (static_cast<double>(anchor_ns - unix_now_ns()) * 1e-9) + duration_s / rate + slack_s;
    return std::chrono::milliseconds(static_cast<long long>(std::max(1.0, left_s) * 1000));
  }
};

}  // namespace coopnav::testing
