// coopnav gnss: one vehicle's GNSS receiver on the bus, simulated from the scenario.
//   every vehicle: coopnav/gnss/raw, its raw observables (pseudorange, carrier phase, Doppler,
//     GPS L1 + L2) from gnss::ObservableSimulator through sim::VehicleReceiver at the
//     cooperative rate: one sky (constellation, atmosphere, shared orbit / clock errors keyed
//     by time) for every vehicle of the run, receiver noise and ambiguities seeded per
//     vehicle; coopnav/gnss/ephemeris (latched, the scenario's broadcast orbits);
//     coopnav/gnss/fix (its position at the cooperative rate, on the scenario's epoch grid).
//   the chief: coopnav/gnss/raw carries the measurement-level L1 pseudoranges its
//     estimator's tight coupling fuses (as the batch runner does); its own carrier-phase
//     epochs feed the CDGNSS engine in-process.
//   --cdgnss (the chief): subscribes to every other vehicle's gnss/raw, discovers deputies from
//     the data, runs gnss::CdgnssEngine (moving base, one RTKLIB rtk_t per deputy, created on
//     its first epoch, dropped after --engine-timeout without epochs) and publishes
//     coopnav/cdgnss/baseline per fixed or float solution. --baseline measurement publishes
//     the scenario's measurement-level baselines instead, paired with deputies' gnss/fix.
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <variant>
#include <vector>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/raw_observables.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "raw_messages.hpp"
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

struct GnssOptions {
  swarm::ServiceOptions service;
  bool cdgnss = false;
  std::string baseline = "engine";  // engine | measurement
  double pairing_wait_s = 0.4;
  double engine_timeout_s = 2.0;
  int max_deputies = 32;
  bool trace = false;
};

// Deputy raw epochs heard on gnss/raw (converted on the DDS thread, consumed by the loop:
// the engine is driven by one thread).
struct RawInbox {
  struct Item {
    std::string vehicle;
    gnss::ObservationEpoch epoch;
  };
  std::mutex mutex;
  std::vector<Item> items;
  RawRejects rejects;
  std::uint64_t bad_epochs = 0;
  std::string last_bad;
};

std::int64_t ms_key(std::int64_t t_ns) { return (t_ns + 500'000) / 1'000'000; }

Eigen::Vector3d ecef_to_geodetic(const Eigen::Vector3d& r) {  // lat, lon, h (WGS84, iterative)
  constexpr double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double p = std::hypot(r.x(), r.y());
  double lat = std::atan2(r.z(), p * (1 - e2)), h = 0.0;
  for (int i = 0; i < 6; ++i) {
    const double N = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
    h = p / std::cos(lat) - N;
    lat = std::atan2(r.z(), p * (1 - e2 * N / (N + h)));
  }
  return {lat, std::atan2(r.y(), r.x()), h};
}

v1::FixStatus to_v1(gnss::FixStatus s) {
  switch (s) {
    case gnss::FixStatus::fixed: return v1::FIX_STATUS_FIXED;
    case gnss::FixStatus::float_ambiguities: return v1::FIX_STATUS_FLOAT;
    case gnss::FixStatus::single: return v1::FIX_STATUS_SINGLE;
    default: return v1::FIX_STATUS_NONE;
  }
}

int run_gnss(const GnssOptions& go) {
  const swarm::ServiceOptions& opt = go.service;
  const bool cdgnss = go.cdgnss;
  const bool engine_mode = go.baseline == "engine";
  const double pairing_wait_s = go.pairing_wait_s, engine_timeout_s = go.engine_timeout_s;
  swarm::install_stop_handlers();
  const sim::Scenario probe = sim::load_scenario(opt.scenario);
  const sim::VehicleSpec* me_probe = nullptr;
  for (const auto& v : probe.vehicles)
    if (v.id == opt.vehicle) me_probe = &v;
  if (me_probe == nullptr) {
    std::fprintf(stderr, "gnss: vehicle '%s' is not in scenario %s\n", opt.vehicle.c_str(), opt.scenario.c_str());
    return 2;
  }
  const bool chief = me_probe->role == sim::Role::chief;
  if (cdgnss && !chief) {
    std::fprintf(stderr, "gnss: --cdgnss runs on the chief; '%s' is a deputy in the scenario\n", opt.vehicle.c_str());
    return 2;
  }
  // The chief's measurement-level streams: its estimator's pseudoranges (and the baselines of
  // --baseline measurement). A deputy needs none.
  const swarm::SimContext ctx = swarm::load_sim(opt, chief);
  const sim::VehicleSpec* me = nullptr;
  for (const auto& v : ctx.scenario.vehicles)
    if (v.id == opt.vehicle) me = &v;
  std::set<std::string> scenario_deputies;
  for (const auto* d : ctx.scenario.deputies()) scenario_deputies.insert(d->id);
  sim::VehicleReceiver receiver(ctx.scenario, *ctx.nav, ctx.seed, opt.vehicle);

  bus::Bus bus(swarm::bus_options(opt, ctx.clock, opt.vehicle));
  bus::Publisher<v1::GnssFix> fix_pub(bus, bus::topic::gnss_fix);
  bus::Publisher<v1::GnssRawEpoch> raw_pub(bus, bus::topic::gnss_raw);
  bus::Publisher<v1::GnssEphemeris> eph_pub(bus, bus::topic::gnss_ephemeris);
  std::unique_ptr<bus::Publisher<v1::CdgnssBaseline>> baseline_pub;
  DeputyEpochs heard;
  RawInbox inbox;
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix_sub;
  std::unique_ptr<bus::Subscription<v1::GnssRawEpoch>> raw_sub;
  std::mutex event_mutex;
  auto on_peer = [&](const bus::PeerEvent& e) {
    std::lock_guard lock(event_mutex);
    std::printf("gnss: peer %s %s (%s)\n", e.vehicle.c_str(), std::string(bus::to_string(e.change)).c_str(),
                std::string(bus::to_string(e.reason)).c_str());
    std::fflush(stdout);
  };
  if (cdgnss) {
    baseline_pub = std::make_unique<bus::Publisher<v1::CdgnssBaseline>>(bus, bus::topic::cdgnss_baseline);
    if (engine_mode) {
      raw_sub = std::make_unique<bus::Subscription<v1::GnssRawEpoch>>(
          bus, bus::topic::gnss_raw,
          [&](const v1::GnssRawEpoch& m, const bus::SampleMeta& meta) {
            if (meta.vehicle == opt.vehicle) return;
            RawRejects rejects;
            std::string why;
            auto e = from_message(m, rejects, &why);
            std::lock_guard lock(inbox.mutex);
            inbox.rejects.satellites += rejects.satellites;
            inbox.rejects.signals += rejects.signals;
            if (!e) {
              ++inbox.bad_epochs;
              inbox.last_bad = std::string(meta.vehicle) + ": " + why;
              return;
            }
            inbox.items.push_back({std::string(meta.vehicle), std::move(*e)});
          },
          on_peer, 256);
    } else {
      fix_sub = std::make_unique<bus::Subscription<v1::GnssFix>>(
          bus, bus::topic::gnss_fix,
          [&](const v1::GnssFix& f, const bus::SampleMeta& meta) {
            if (meta.vehicle == opt.vehicle) return;
            heard.add(std::string(meta.vehicle), f.header().t_gps_ns());
          },
          on_peer);
    }
  }
  std::printf("gnss: %s (%s%s) on %s domain %d, clock %s\n", opt.vehicle.c_str(), chief ? "chief" : "deputy",
              cdgnss ? (engine_mode ? ", cdgnss engine" : ", cdgnss measurement level") : "", opt.dds.c_str(), opt.domain,
              ctx.clock.spec().c_str());
  std::fflush(stdout);

  // Broadcast orbits, latched: per satellite the ephemeris nearest the run's start.
  std::uint64_t ephemerides = 0;
  {
    std::map<std::string, gnss::KeplerEphemeris> nearest;
    for (const auto& e : ctx.nav->ephemerides()) {
      const auto* k = std::get_if<gnss::KeplerEphemeris>(&e);
      if (k == nullptr) continue;
      const std::string key = satellite_key(k->satellite);
      auto it = nearest.find(key);
      if (it == nearest.end() || std::llabs(k->toe_gps_ns - ctx.t0_gps_ns) < std::llabs(it->second.toe_gps_ns - ctx.t0_gps_ns))
        nearest[key] = *k;
    }
    v1::GnssEphemeris m;
    for (const auto& [key, k] : nearest) {
      m.Clear();
      m.mutable_header()->set_t_gps_ns(std::max(ctx.t0_gps_ns, ctx.clock.now_gps_ns()));
      m.mutable_header()->set_source("sim-gnss");
      to_message(k, m);
      if (eph_pub.publish(m, key) == bus::PublishResult::ok) ++ephemerides;
    }
  }

  const double fix_dt = 1.0 / ctx.scenario.cooperative.rate_hz;
  const double t_start = std::max(0.0, ctx.now_s());
  // The scenario's cooperative epoch grid (k / rate): the epochs a CDGNSS engine pairs.
  long k_fix = static_cast<long>(std::floor(t_start * ctx.scenario.cooperative.rate_hz)) + 1;
  long k_obs = k_fix;
  const auto& raw = ctx.streams.gnss;
  const auto& coop = ctx.streams.cooperative;
  std::size_t i_raw = 0, i_coop = 0;
  while (i_raw < raw.size() && raw[i_raw].t_s < t_start) ++i_raw;
  while (i_coop < coop.size() && coop[i_coop].t_s < t_start) ++i_coop;

  struct Engine {
    gnss::DeputyId id = 0;
    std::uint64_t baselines = 0, unusable = 0, unpaired = 0;
    std::int64_t last_paired_ns = 0;
    double last_heard_s = 0.0;
  };
  std::map<std::string, Engine> engines;  // one per deputy discovered from the data
  std::map<gnss::DeputyId, std::string> name_of;
  gnss::DeputyId next_id = 1;
  std::uint64_t fixes = 0, raws = 0, observed = 0, baselines = 0, unknown_deputy = 0, engines_created = 0, engines_dropped = 0,
                over_capacity = 0;
  const double pr_sigma = ctx.scenario.gnss.pseudorange_sigma_m;
  v1::GnssFix fix;
  v1::GnssRawEpoch epoch;
  v1::CdgnssBaseline b;

  auto publish_engine_baseline = [&](const gnss::CdgnssBaseline& s) {
    const auto name = name_of.find(s.deputy);
    if (name == name_of.end()) return;
    Engine& e = engines[name->second];
    if (s.status != gnss::FixStatus::fixed && s.status != gnss::FixStatus::float_ambiguities) {
      ++e.unusable;  // no carrier-phase solution: the estimator gets nothing for this epoch
      return;
    }
    const gnss::DeputyHealth* h = nullptr;
    b.Clear();
    b.mutable_header()->set_t_gps_ns(s.t_gps_ns);
    b.mutable_header()->set_source("cdgnss");
    b.set_deputy(name->second);
    set_vec(b.mutable_r_sd_ned_m(), s.r_sd_ned_m);
    set_cov(b.mutable_r_sd_cov_ned_m2(), s.cov_r_sd_ned_m2);
    set_vec(b.mutable_r_sd_ecef_m(), s.r_sd_ecef_m);
    const Eigen::Vector3d llh = ecef_to_geodetic(s.r_chief_ecef_m);
    b.mutable_chief_position()->set_lat_rad(llh.x());
    b.mutable_chief_position()->set_lon_rad(llh.y());
    b.mutable_chief_position()->set_height_m(llh.z());
    b.set_status(to_v1(s.status));
    b.set_ar_ratio(s.ratio);
    b.set_satellites_used(static_cast<std::uint32_t>(s.satellites));
    b.set_age_of_differential_s(s.age_s);
    (void)h;
    b.set_mode("moving-base");
    if (baseline_pub->publish(b, name->second) == bus::PublishResult::ok) {
      ++e.baselines;
      ++baselines;
      e.last_paired_ns = s.t_gps_ns;
      if (go.trace)
        std::printf("trace baseline %s %lld %lld\n", name->second.c_str(), static_cast<long long>(ms_key(s.t_gps_ns)),
                    static_cast<long long>(swarm::unix_now_ns()));
    }
  };
  std::unique_ptr<gnss::CdgnssEngine> engine;
  if (cdgnss && engine_mode)
    engine = std::make_unique<gnss::CdgnssEngine>(*ctx.nav, sim::cdgnss_engine_options(ctx.scenario), publish_engine_baseline);
  auto drop_engine = [&](std::map<std::string, Engine>::iterator it, double now, double silent_s) {
    ++engines_dropped;
    std::printf("cdgnss: engine dropped for %s at t=%.1f s (no epoch for %.1f s; %llu baselines)\n", it->first.c_str(), now,
                silent_s, static_cast<unsigned long long>(it->second.baselines));
    std::fflush(stdout);
    if (engine) {
      engine->remove_deputy(it->second.id);
      name_of.erase(it->second.id);
    }
    return engines.erase(it);
  };

  while (!swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s + pairing_wait_s + 0.5) break;
    for (;; ++k_fix) {
      const double t_fix = static_cast<double>(k_fix) * fix_dt;
      if (t_fix > now || t_fix > ctx.scenario.duration_s + 1e-9) break;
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
    // Raw observables on the cooperative grid: a deputy publishes them, the chief's feed its engine.
    for (;; ++k_obs) {
      const double t_obs = static_cast<double>(k_obs) * fix_dt;
      if (t_obs > now || t_obs > ctx.scenario.duration_s + 1e-9) break;
      const gnss::ObservationEpoch e = receiver.observe(t_obs);
      ++observed;
      if (chief) {
        if (engine) engine->push_chief(e);
        continue;
      }
      epoch.Clear();
      to_message(e, epoch);
      epoch.mutable_header()->set_source("sim-gnss");
      epoch.set_receiver_model("coopnav ObservableSimulator");
      if (raw_pub.publish(epoch) == bus::PublishResult::ok) {
        ++raws;
        if (go.trace)
          std::printf("trace raw %s %lld %lld\n", opt.vehicle.c_str(), static_cast<long long>(ms_key(e.t_gps_ns)),
                      static_cast<long long>(swarm::unix_now_ns()));
      }
    }
    if (chief) {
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
        if (raw_pub.publish(epoch) == bus::PublishResult::ok) ++raws;
      }
    }
    if (engine) {
      std::vector<RawInbox::Item> items;
      {
        std::lock_guard lock(inbox.mutex);
        items.swap(inbox.items);
      }
      for (auto& item : items) {
        auto it = engines.find(item.vehicle);
        if (it == engines.end()) {
          if (static_cast<int>(engines.size()) >= go.max_deputies) {
            if (over_capacity++ == 0)
              std::printf("cdgnss: %s ignored: %d deputies already (--max-deputies)\n", item.vehicle.c_str(), go.max_deputies);
            continue;
          }
          it = engines.emplace(item.vehicle, Engine{}).first;
          it->second.id = next_id++;
          name_of[it->second.id] = item.vehicle;
          engine->add_deputy(it->second.id);
          ++engines_created;
          std::printf("cdgnss: engine created for %s at t=%.1f s\n", item.vehicle.c_str(), now);
          std::fflush(stdout);
        }
        it->second.last_heard_s = now;
        engine->push_deputy(it->second.id, item.epoch);
      }
      for (auto it = engines.begin(); it != engines.end();) {
        const double silent_s = now - it->second.last_heard_s;
        if (silent_s > engine_timeout_s) it = drop_engine(it, now, silent_s);
        else ++it;
      }
    } else if (baseline_pub) {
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
        b.set_mode("moving-base (measurement level)");
        if (baseline_pub->publish(b, c.deputy_id) == bus::PublishResult::ok) {
          ++e.baselines;
          ++baselines;
        }
      }
      // An engine whose deputy went silent is dropped (recreated if it comes back).
      for (auto it = engines.begin(); it != engines.end();) {
        const double silent_s = static_cast<double>(ctx.gps_ns_at(now - pairing_wait_s) - it->second.last_paired_ns) * 1e-9;
        if (silent_s > engine_timeout_s) it = drop_engine(it, now, silent_s);
        else ++it;
      }
      for (const auto& [id, t] : heard.last_epochs()) {
        (void)t;
        if (!scenario_deputies.count(id) && unknown_deputy == 0) {
          std::printf("cdgnss: %s is not a deputy of the scenario; its epochs are not paired\n", id.c_str());
          unknown_deputy = 1;
        }
      }
    }
    if (go.trace) std::fflush(stdout);
    swarm::nap_ms(go.trace ? 1 : 5);
  }
  std::printf("gnss: %s done: %llu fixes, %llu raw epochs published, %llu observed, %llu ephemerides, %llu baselines, "
              "engines created %llu dropped %llu\n",
              opt.vehicle.c_str(), static_cast<unsigned long long>(fixes), static_cast<unsigned long long>(raws),
              static_cast<unsigned long long>(observed), static_cast<unsigned long long>(ephemerides),
              static_cast<unsigned long long>(baselines), static_cast<unsigned long long>(engines_created),
              static_cast<unsigned long long>(engines_dropped));
  if (engine) {
    for (const auto& [name, e] : engines) {
      const gnss::DeputyHealth* h = engine->health(e.id);
      if (h == nullptr) continue;
      std::printf("cdgnss: %s: %llu epochs, %llu solved (%llu fixed, %llu float), %llu failed, %llu unmatched, %llu rejected "
                  "signals, %llu resets, %llu baselines published\n",
                  name.c_str(), static_cast<unsigned long long>(h->epochs_received),
                  static_cast<unsigned long long>(h->epochs_solved), static_cast<unsigned long long>(h->epochs_fixed),
                  static_cast<unsigned long long>(h->epochs_float), static_cast<unsigned long long>(h->epochs_failed),
                  static_cast<unsigned long long>(h->unmatched_epochs), static_cast<unsigned long long>(h->rejected_signals),
                  static_cast<unsigned long long>(h->resets), static_cast<unsigned long long>(e.baselines));
    }
    std::lock_guard lock(inbox.mutex);
    std::printf("cdgnss: rejected on arrival: %llu epochs%s%s, %llu satellites, %llu signals; %llu deputies over capacity\n",
                static_cast<unsigned long long>(inbox.bad_epochs), inbox.last_bad.empty() ? "" : " (last: ",
                inbox.last_bad.empty() ? "" : (inbox.last_bad + ")").c_str(),
                static_cast<unsigned long long>(inbox.rejects.satellites), static_cast<unsigned long long>(inbox.rejects.signals),
                static_cast<unsigned long long>(over_capacity));
  }
  return 0;
}

}  // namespace

void add_gnss_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<GnssOptions>();
  CLI::App* cmd = app.add_subcommand("gnss", "a vehicle's GNSS receiver (simulated) -> gnss/raw, gnss/ephemeris, gnss/fix; --cdgnss: cdgnss/baseline");
  swarm::add_service_options(*cmd, opt->service);
  cmd->add_flag("--cdgnss", opt->cdgnss, "chief: run the CDGNSS engine on every deputy's gnss/raw and publish cdgnss/baseline per deputy");
  cmd->add_option("--baseline", opt->baseline, "engine (RTKLIB on the raw observables) or measurement (the scenario's measurement-level baselines)")
      ->check(CLI::IsMember({"engine", "measurement"}));
  cmd->add_option("--pairing-wait", opt->pairing_wait_s, "measurement level: simulated seconds to wait for a deputy epoch")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--engine-timeout", opt->engine_timeout_s, "drop a deputy's engine after this many silent simulated seconds")
      ->check(CLI::Range(0.1, 60.0));
  cmd->add_option("--max-deputies", opt->max_deputies, "engines at most (further vehicles are counted and ignored)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--trace", opt->trace, "print 'trace raw|baseline ID EPOCH_MS WALL_NS' per epoch (latency benchmark)");
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_gnss(*opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "gnss: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
