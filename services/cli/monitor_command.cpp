// coopnav monitor: the ground station's view of a domain. A live table of every vehicle
// heard (role, last heard, GNSS fix, baselines, deputies in the chief's filter, attitude and
// bias sigmas, error against sim/truth when present) and join/leave events. --json prints
// one JSON object per line: {"event":"nav",...} per nav/state, {"event":"peer",...} per
// join/leave, {"event":"traffic",...} per vehicle and --interval (cumulative fixes, baselines,
// LOS, nav/state), {"event":"summary",...} at exit.
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "commands.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

struct VehicleView {
  std::string role = "deputy";
  std::int64_t last_heard_ns = 0;
  std::string fix = "-";
  std::map<std::string, std::uint64_t> baselines;  // chief: per deputy
  std::uint64_t los = 0;
  std::vector<std::string> deputies_used;
  double att_sigma_deg[3] = {0, 0, 0};
  double acc_sigma = 0, gyro_sigma = 0;
  std::optional<v1::SimTruth> truth;
  double heading_err_deg = NAN, acc_err = NAN, gyro_err = NAN;
  std::uint64_t nav_states = 0, fixes = 0;
  bool online = true;
};

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out;
}

const char* fix_name(v1::FixStatus s) {
  switch (s) {
    case v1::FIX_STATUS_SINGLE:
      return "single";
    case v1::FIX_STATUS_FIXED:
      return "fixed";
    case v1::FIX_STATUS_FLOAT:
      return "float";
    case v1::FIX_STATUS_DGPS:
      return "dgps";
    default:
      return "none";
  }
}

struct MonitorOptions {
  swarm::ServiceOptions service;
  bool json = false;
  double interval_s = 1.0;
  double until_s = 0.0;  // simulated seconds since the scenario start; 0: until a signal
};

int run_monitor(const MonitorOptions& opt) {
  swarm::install_stop_handlers();
  const swarm::SimContext ctx = swarm::load_sim(opt.service, false);
  const std::string self = opt.service.vehicle.empty() ? "ground" : opt.service.vehicle;
  bus::Bus bus(swarm::bus_options(opt.service, ctx.clock, self));
  std::mutex mutex;
  std::map<std::string, VehicleView> vehicles;
  std::uint64_t joins = 0, leaves = 0, nav_lines = 0;
  auto t_rel = [&](std::int64_t t_ns) { return static_cast<double>(t_ns - ctx.t0_gps_ns) * 1e-9; };
  auto on_peer = [&](const bus::PeerEvent& e) {
    std::lock_guard lock(mutex);
    auto& v = vehicles[e.vehicle];
    const bool joined = e.change == bus::PeerChange::joined;
    v.online = joined;
    joined ? ++joins : ++leaves;
    if (opt.json) {
      std::printf(
          "{\"event\":\"peer\",\"vehicle\":\"%s\",\"topic\":\"%s\",\"change\":\"%s\",\"reason\":\"%s\",\"t_"
          "s\":%.3f}\n",
          json_escape(e.vehicle).c_str(), json_escape(e.topic).c_str(),
          std::string(bus::to_string(e.change)).c_str(), std::string(bus::to_string(e.reason)).c_str(),
          t_rel(e.t_gps_ns));
    } else {
      std::printf("monitor: %8.1f s  %-10s %s %s (%s)\n", t_rel(e.t_gps_ns), e.vehicle.c_str(),
                  std::string(bus::to_string(e.change)).c_str(), e.topic.c_str(),
                  std::string(bus::to_string(e.reason)).c_str());
    }
    std::fflush(stdout);
  };
  bus::Subscription<v1::GnssFix> fix_sub(
      bus, bus::topic::gnss_fix,
      [&](const v1::GnssFix& f, const bus::SampleMeta& m) {
        std::lock_guard lock(mutex);
        auto& v = vehicles[std::string(m.vehicle)];
        v.last_heard_ns = std::max(v.last_heard_ns, m.stamp_ns);
        v.fix = fix_name(f.status());
        ++v.fixes;
      },
      on_peer);
  bus::Subscription<v1::CdgnssBaseline> baseline_sub(
      bus, bus::topic::cdgnss_baseline, [&](const v1::CdgnssBaseline& b, const bus::SampleMeta& m) {
        std::lock_guard lock(mutex);
        auto& v = vehicles[std::string(m.vehicle)];
        v.role = "chief";
        v.last_heard_ns = std::max(v.last_heard_ns, m.stamp_ns);
        ++v.baselines[b.deputy()];
      });
  bus::Subscription<v1::VisionLos> los_sub(bus, bus::topic::vision_los,
                                           [&](const v1::VisionLos&, const bus::SampleMeta& m) {
                                             std::lock_guard lock(mutex);
                                             ++vehicles[std::string(m.vehicle)].los;
                                           });
  bus::Subscription<v1::SimTruth> truth_sub(bus, bus::topic::sim_truth,
                                            [&](const v1::SimTruth& t, const bus::SampleMeta& m) {
                                              std::lock_guard lock(mutex);
                                              vehicles[std::string(m.vehicle)].truth = t;
                                            });
  bus::Subscription<v1::NavState> nav_sub(
      bus, bus::topic::nav_state,
      [&](const v1::NavState& n, const bus::SampleMeta& m) {
        std::lock_guard lock(mutex);
        auto& v = vehicles[std::string(m.vehicle)];
        v.role = "chief";
        v.last_heard_ns = std::max(v.last_heard_ns, m.stamp_ns);
        ++v.nav_states;
        v.deputies_used.assign(n.deputies_used().begin(), n.deputies_used().end());
        const auto& d = n.error_covariance().values();
        auto sd = [&](int i) { return i < d.size() ? std::sqrt(std::max(0.0, d[i])) : NAN; };
        for (int i = 0; i < 3; ++i) v.att_sigma_deg[i] = sd(6 + i) / swarm::kDeg;
        v.acc_sigma = std::max({sd(9), sd(10), sd(11)});
        v.gyro_sigma = std::max({sd(12), sd(13), sd(14)});
        if (v.truth && std::llabs(v.truth->header().t_gps_ns() - n.header().t_gps_ns()) < 500'000'000) {
          v.heading_err_deg =
              std::remainder(n.attitude().heading_rad() - v.truth->attitude().heading_rad(), 2 * swarm::kPi) /
              swarm::kDeg;
          const auto& a = n.accel_bias_b_mps2();
          const auto& ta = v.truth->accel_bias_b_mps2();
          v.acc_err = std::sqrt(std::pow(a.x() - ta.x(), 2) + std::pow(a.y() - ta.y(), 2) +
                                std::pow(a.z() - ta.z(), 2));
          const auto& g = n.gyro_bias_b_radps();
          const auto& tg = v.truth->gyro_bias_b_radps();
          v.gyro_err = std::sqrt(std::pow(g.x() - tg.x(), 2) + std::pow(g.y() - tg.y(), 2) +
                                 std::pow(g.z() - tg.z(), 2));
        }
        if (opt.json) {
          std::string used;
          for (const auto& u : v.deputies_used) used += (used.empty() ? "\"" : ",\"") + json_escape(u) + "\"";
          // Per-deputy fused counts, and what never reached the filter ("bus" and "input" sources).
          std::string fused, rejected;
          for (const auto& src : n.sources()) {
            if (src.source().rfind("coop/", 0) == 0) {
              fused += (fused.empty() ? "\"" : ",\"") + json_escape(src.source().substr(5)) +
                       "\":" + std::to_string(src.accepted());
            } else if (src.source() == "bus" || src.source() == "input") {
              for (const auto& r : src.rejected())
                rejected += (rejected.empty() ? "\"" : ",\"") + src.source() + "/" + json_escape(r.reason()) +
                            "\":" + std::to_string(r.count());
            }
          }
          std::printf(
              "{\"event\":\"nav\",\"vehicle\":\"%s\",\"t_s\":%.3f,\"deputies_used\":[%s],\"n_deputies\":%zu,"
              "\"att_sigma_deg\":[%.4f,%.4f,%.4f],"
              "\"acc_bias_sigma_mps2\":%.3e,\"gyro_bias_sigma_radps\":%.3e,\"heading_err_deg\":%.4f,\"acc_"
              "bias_err_mps2\":%.4e,"
              "\"gyro_bias_err_radps\":%.4e,\"imu_samples\":%llu,\"fused\":{%s},\"not_fused\":{%s}}\n",
              json_escape(std::string(m.vehicle)).c_str(), t_rel(n.header().t_gps_ns()), used.c_str(),
              v.deputies_used.size(), v.att_sigma_deg[0], v.att_sigma_deg[1], v.att_sigma_deg[2], v.acc_sigma,
              v.gyro_sigma, std::isfinite(v.heading_err_deg) ? v.heading_err_deg : 0.0,
              std::isfinite(v.acc_err) ? v.acc_err : -1.0, std::isfinite(v.gyro_err) ? v.gyro_err : -1.0,
              static_cast<unsigned long long>(n.imu_samples()), fused.c_str(), rejected.c_str());
          std::fflush(stdout);
        }
        ++nav_lines;
      },
      on_peer);
  if (!opt.json) {
    std::printf("monitor: domain %d on %s, clock %s\n", opt.service.domain, opt.service.dds.c_str(),
                ctx.clock.spec().c_str());
    std::fflush(stdout);
  }

  std::int64_t next_table_ns = swarm::unix_now_ns();
  while (!swarm::stop_requested()) {
    const double now_s = ctx.now_s();
    if (opt.until_s > 0.0 && now_s > opt.until_s) break;
    // JSON: every interval one "traffic" line per vehicle with its cumulative counts, so that
    // scripts see which streams keep flowing (e.g. baselines while the estimator restarts).
    if (opt.json && swarm::unix_now_ns() >= next_table_ns) {
      next_table_ns += static_cast<std::int64_t>(opt.interval_s * 1e9);
      std::lock_guard lock(mutex);
      for (const auto& [id, v] : vehicles) {
        std::uint64_t baselines = 0;
        for (const auto& [d, n] : v.baselines) baselines += n;
        std::printf(
            "{\"event\":\"traffic\",\"vehicle\":\"%s\",\"t_s\":%.3f,\"fixes\":%llu,\"baselines\":%llu,"
            "\"los\":%llu,"
            "\"nav_states\":%llu}\n",
            json_escape(id).c_str(), now_s, static_cast<unsigned long long>(v.fixes),
            static_cast<unsigned long long>(baselines), static_cast<unsigned long long>(v.los),
            static_cast<unsigned long long>(v.nav_states));
      }
      std::fflush(stdout);
    }
    if (!opt.json && swarm::unix_now_ns() >= next_table_ns) {
      next_table_ns += static_cast<std::int64_t>(opt.interval_s * 1e9);
      std::lock_guard lock(mutex);
      std::printf("\n-- t = %7.1f s -- %zu vehicles --\n", now_s, vehicles.size());
      std::printf("%-10s %-6s %-7s %8s %-6s %-22s %-18s %-21s %9s %9s %9s\n", "vehicle", "role", "state",
                  "heard_s", "fix", "baselines", "deputies_in_filter", "att_sigma_deg(n,e,d)", "hdg_err",
                  "acc_err", "gyro_err");
      for (const auto& [id, v] : vehicles) {
        std::string bl, used;
        for (const auto& [d, n] : v.baselines) bl += d + ":" + std::to_string(n) + " ";
        for (const auto& u : v.deputies_used) used += u + " ";
        char att[64] = "-";
        if (v.nav_states)
          std::snprintf(att, sizeof att, "%.3f %.3f %.3f", v.att_sigma_deg[0], v.att_sigma_deg[1],
                        v.att_sigma_deg[2]);
        std::printf("%-10s %-6s %-7s %8.1f %-6s %-22s %-18s %-21s %9.3f %9.2e %9.2e\n", id.c_str(),
                    v.role.c_str(), v.online ? "online" : "left",
                    v.last_heard_ns ? t_rel(v.last_heard_ns) : 0.0, v.fix.c_str(),
                    bl.empty() ? "-" : bl.c_str(), used.empty() ? "-" : used.c_str(), att, v.heading_err_deg,
                    v.acc_err, v.gyro_err);
      }
      std::fflush(stdout);
    }
    swarm::nap_ms(20);
  }
  std::lock_guard lock(mutex);
  if (opt.json) {
    std::printf(
        "{\"event\":\"summary\",\"vehicles\":%zu,\"joins\":%llu,\"leaves\":%llu,\"nav_states\":%llu}\n",
        vehicles.size(), static_cast<unsigned long long>(joins), static_cast<unsigned long long>(leaves),
        static_cast<unsigned long long>(nav_lines));
  } else {
    std::printf("monitor: done: %zu vehicles seen, %llu joins, %llu leaves, %llu nav/state\n",
                vehicles.size(), static_cast<unsigned long long>(joins),
                static_cast<unsigned long long>(leaves), static_cast<unsigned long long>(nav_lines));
  }
  return 0;
}

}  // namespace

void add_monitor_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<MonitorOptions>();
  CLI::App* cmd =
      app.add_subcommand("monitor", "ground station view: every vehicle on the domain, join/leave events");
  swarm::add_service_options(*cmd, opt->service, false);
  cmd->add_flag("--json", opt->json, "one JSON object per line per nav/state and per join/leave");
  cmd->add_option("--interval", opt->interval_s, "table refresh, wall seconds")->check(CLI::Range(0.1, 60.0));
  cmd->add_option("--until", opt->until_s, "exit at this simulated time (s since the scenario start)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_monitor(*opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "monitor: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
