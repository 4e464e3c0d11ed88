// coopnav gnss: one vehicle's GNSS receiver on the bus, simulated from the scenario.
//   every vehicle: coopnav/gnss/fix (its position, at the cooperative rate, on the epoch grid
//     of the scenario: the epochs a CDGNSS engine pairs);
//   the chief also: coopnav/gnss/raw (GPS L1 C/A pseudoranges of the scenario's sky);
//   --cdgnss (the chief): subscribes to every other vehicle's gnss/fix, discovers deputies
//     from the data, pairs each deputy epoch with the chief's by GPS time, and publishes
//     coopnav/cdgnss/baseline per paired deputy epoch.
// The sim library generates observables at measurement level (no carrier phase), so the
// baseline values are the scenario's measurement-level CDGNSS baselines (truth plus the
// scenario's white and correlated error), not the output of the RTKLIB engine.
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

void set_vec(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

void set_cov(v1::Covariance3* out, const Eigen::Matrix3d& P) {
  out->clear_upper();
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) out->add_upper(P(r, c));
}

// Deputy epochs heard on gnss/fix, per deputy (written on the DDS thread, read by the loop).
class DeputyEpochs {
 public:
  void add(const std::string& deputy, std::int64_t t_ns) {
    std::lock_guard lock(mutex_);
    auto& q = epochs_[deputy];
    q.push_back(t_ns);
    while (q.size() > 256) q.pop_front();
  }
  // True when `deputy` has an epoch within `tolerance_ns` of t_ns.
  bool has(const std::string& deputy, std::int64_t t_ns, std::int64_t tolerance_ns) const {
    std::lock_guard lock(mutex_);
    const auto it = epochs_.find(deputy);
    if (it == epochs_.end()) return false;
    for (const std::int64_t e : it->second)
      if (std::llabs(e - t_ns) <= tolerance_ns) return true;
    return false;
  }
  std::map<std::string, std::int64_t> last_epochs() const {
    std::lock_guard lock(mutex_);
    std::map<std::string, std::int64_t> out;
    for (const auto& [id, q] : epochs_)
      if (!q.empty()) out[id] = q.back();
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::deque<std::int64_t>> epochs_;
};

int run_gnss(const swarm::ServiceOptions& opt, bool cdgnss, double pairing_wait_s, double engine_timeout_s) {
  swarm::install_stop_handlers();
  const swarm::SimContext ctx = swarm::load_sim(opt, true);
  const sim::VehicleSpec* me = nullptr;
  for (const auto& v : ctx.scenario.vehicles)
    if (v.id == opt.vehicle) me = &v;
  if (me == nullptr) {
    std::fprintf(stderr, "gnss: vehicle '%s' is not in scenario %s\n", opt.vehicle.c_str(), opt.scenario.c_str());
    return 2;
  }
  const bool chief = me->role == sim::Role::chief;
  if (cdgnss && !chief) {
    std::fprintf(stderr, "gnss: --cdgnss runs on the chief; '%s' is a deputy in the scenario\n", opt.vehicle.c_str());
    return 2;
  }
  std::set<std::string> scenario_deputies;
  for (const auto* d : ctx.scenario.deputies()) scenario_deputies.insert(d->id);

  bus::Bus bus(swarm::bus_options(opt, ctx.clock, opt.vehicle));
  bus::Publisher<v1::GnssFix> fix_pub(bus, bus::topic::gnss_fix);
  std::unique_ptr<bus::Publisher<v1::GnssRawEpoch>> raw_pub;
  std::unique_ptr<bus::Publisher<v1::CdgnssBaseline>> baseline_pub;
  DeputyEpochs heard;
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix_sub;
  std::mutex event_mutex;
  if (chief) raw_pub = std::make_unique<bus::Publisher<v1::GnssRawEpoch>>(bus, bus::topic::gnss_raw);
  if (cdgnss) {
    baseline_pub = std::make_unique<bus::Publisher<v1::CdgnssBaseline>>(bus, bus::topic::cdgnss_baseline);
    fix_sub = std::make_unique<bus::Subscription<v1::GnssFix>>(
        bus, bus::topic::gnss_fix,
        [&](const v1::GnssFix& f, const bus::SampleMeta& meta) {
          if (meta.vehicle == opt.vehicle) return;
          heard.add(std::string(meta.vehicle), f.header().t_gps_ns());
        },
        [&](const bus::PeerEvent& e) {
          std::lock_guard lock(event_mutex);
          std::printf("gnss: peer %s %s on gnss/fix (%s)\n", e.vehicle.c_str(), std::string(bus::to_string(e.change)).c_str(),
                      std::string(bus::to_string(e.reason)).c_str());
          std::fflush(stdout);
        });
  }
  std::printf("gnss: %s (%s%s) on %s domain %d, clock %s\n", opt.vehicle.c_str(), chief ? "chief" : "deputy",
              cdgnss ? ", cdgnss" : "", opt.dds.c_str(), opt.domain, ctx.clock.spec().c_str());
  std::fflush(stdout);

  const double fix_dt = 1.0 / ctx.scenario.cooperative.rate_hz;
  const double t_start = std::max(0.0, ctx.now_s());
  double t_fix = fix_dt;  // the scenario's epoch grid (same accumulation as the simulator)
  while (t_fix < t_start) t_fix += fix_dt;
  const auto& raw = ctx.streams.gnss;
  const auto& coop = ctx.streams.cooperative;
  std::size_t i_raw = 0, i_coop = 0;
  while (i_raw < raw.size() && raw[i_raw].t_s < t_start) ++i_raw;
  while (i_coop < coop.size() && coop[i_coop].t_s < t_start) ++i_coop;

  struct Engine {
    std::uint64_t baselines = 0, unpaired = 0;
    std::int64_t last_paired_ns = 0;
  };
  std::map<std::string, Engine> engines;  // one per deputy discovered from the data
  std::uint64_t fixes = 0, raws = 0, baselines = 0, unknown_deputy = 0, engines_created = 0, engines_dropped = 0;
  const double pr_sigma = ctx.scenario.gnss.pseudorange_sigma_m;
  v1::GnssFix fix;
  v1::GnssRawEpoch epoch;
  v1::CdgnssBaseline b;

  while (!swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s + pairing_wait_s + 0.5) break;
    for (; t_fix <= now && t_fix <= ctx.scenario.duration_s + 1e-9; t_fix += fix_dt) {
      const sim::TruthState x = sim::truth_at(*me->path, ctx.scenario.origin, t_fix);
      fix.Clear();
      fix.mutable_header()->set_t_gps_ns(ctx.gps_ns_at(t_fix));
      fix.mutable_header()->set_source("sim-gnss");
      fix.set_status(v1::FIX_STATUS_SINGLE);
      fix.set_solver("scenario truth");
      fix.mutable_position()->set_lat_rad(x.lat_rad);
      fix.mutable_position()->set_lon_rad(x.lon_rad);
      fix.mutable_position()->set_height_m(x.height_m);
      set_vec(fix.mutable_v_ned_mps(), x.v_ned_mps);
      set_cov(fix.mutable_position_cov_ned_m2(), Eigen::Matrix3d::Identity() * pr_sigma * pr_sigma);
      if (fix_pub.publish(fix) == bus::PublishResult::ok) ++fixes;
    }
    if (raw_pub) {
      for (; i_raw < raw.size() && raw[i_raw].t_s <= now; ++i_raw) {
        epoch.Clear();
        epoch.mutable_header()->set_t_gps_ns(ctx.gps_ns_at(raw[i_raw].t_s));
        epoch.mutable_header()->set_source("sim-gnss");
        epoch.set_receiver_index(2);
        epoch.set_receiver_model("coopnav sim (measurement level)");
        for (const auto& p : raw[i_raw].satellites) {
          auto* s = epoch.add_satellites();
          s->mutable_satellite()->set_constellation(v1::CONSTELLATION_GPS);
          s->mutable_satellite()->set_prn(static_cast<std::uint32_t>(p.prn));
          auto* sig = s->add_signals();
          sig->set_rtklib_code(1);
          sig->set_rinex_code("1C");
          sig->set_pseudorange_m(p.pseudorange_m);
          sig->set_pseudorange_sigma_m(pr_sigma);
          sig->set_cn0_dbhz(45.0);
        }
        if (raw_pub->publish(epoch) == bus::PublishResult::ok) ++raws;
      }
    }
    if (baseline_pub) {
      // Pair once the deputy's epoch had time to arrive.
      for (; i_coop < coop.size() && coop[i_coop].t_s <= now - pairing_wait_s; ++i_coop) {
        const auto& c = coop[i_coop];
        const std::int64_t t_ns = ctx.gps_ns_at(c.t_s);
        if (!heard.has(c.deputy_id, t_ns, 1'000'000)) {
          auto it = engines.find(c.deputy_id);
          if (it != engines.end()) ++it->second.unpaired;
          continue;
        }
        auto [it, created] = engines.try_emplace(c.deputy_id);
        if (created) {
          ++engines_created;
          std::printf("cdgnss: engine created for %s at t=%.1f s\n", c.deputy_id.c_str(), c.t_s);
          std::fflush(stdout);
        }
        Engine& e = it->second;
        e.last_paired_ns = t_ns;
        b.Clear();
        b.mutable_header()->set_t_gps_ns(t_ns);
        b.mutable_header()->set_source("cdgnss");
        b.set_deputy(c.deputy_id);
        set_vec(b.mutable_r_sd_ned_m(), c.r_sd_ned_m);
        set_cov(b.mutable_r_sd_cov_ned_m2(), c.cov_r_sd_ned_m2);
        b.set_status(v1::FIX_STATUS_FIXED);
        b.set_fix_ratio(1.0);
        b.set_mode("moving-base");
        if (baseline_pub->publish(b, c.deputy_id) == bus::PublishResult::ok) {
          ++e.baselines;
          ++baselines;
        }
      }
      // An engine whose deputy went silent is dropped (recreated if it comes back).
      for (auto it = engines.begin(); it != engines.end();) {
        const double silent_s = static_cast<double>(ctx.gps_ns_at(now - pairing_wait_s) - it->second.last_paired_ns) * 1e-9;
        if (silent_s > engine_timeout_s) {
          ++engines_dropped;
          std::printf("cdgnss: engine dropped for %s at t=%.1f s (no epoch for %.1f s; %llu baselines)\n", it->first.c_str(), now,
                      silent_s, static_cast<unsigned long long>(it->second.baselines));
          std::fflush(stdout);
          it = engines.erase(it);
        } else {
          ++it;
        }
      }
      for (const auto& [id, t] : heard.last_epochs()) {
        (void)t;
        if (!scenario_deputies.count(id) && unknown_deputy == 0) {
          std::printf("cdgnss: %s is not a deputy of the scenario; its epochs are not paired\n", id.c_str());
          unknown_deputy = 1;
        }
      }
    }
    swarm::nap_ms(5);
  }
  std::printf("gnss: %s done: %llu fixes, %llu raw epochs, %llu baselines, engines created %llu dropped %llu\n",
              opt.vehicle.c_str(), static_cast<unsigned long long>(fixes), static_cast<unsigned long long>(raws),
              static_cast<unsigned long long>(baselines), static_cast<unsigned long long>(engines_created),
              static_cast<unsigned long long>(engines_dropped));
  return 0;
}

}  // namespace

void add_gnss_command(CLI::App& app, Registry& registry) {
  struct Options {
    swarm::ServiceOptions service;
    bool cdgnss = false;
    double pairing_wait_s = 0.4;
    double engine_timeout_s = 2.0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("gnss", "a vehicle's GNSS receiver (simulated) -> gnss/fix, gnss/raw; --cdgnss: cdgnss/baseline");
  swarm::add_service_options(*cmd, opt->service);
  cmd->add_flag("--cdgnss", opt->cdgnss, "chief: pair every deputy's epochs and publish cdgnss/baseline per deputy");
  cmd->add_option("--pairing-wait", opt->pairing_wait_s, "simulated seconds to wait for a deputy epoch")->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--engine-timeout", opt->engine_timeout_s, "drop a deputy's engine after this many silent seconds")
      ->check(CLI::Range(0.1, 60.0));
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_gnss(opt->service, opt->cdgnss, opt->pairing_wait_s, opt->engine_timeout_s);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "gnss: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
