// coopnav gnss: one vehicle's GNSS receiver on the bus: simulated from the scenario, or a
// real receiver (--source, see receiver_source.hpp and docs/deploy.md).
//   every vehicle: coopnav/gnss/raw (its observation epochs), coopnav/gnss/ephemeris (latched,
//     keyed per satellite and message), coopnav/gnss/fix, coopnav/vehicle/status (key "gnss").
//   --source sim (default): raw observables (pseudorange, carrier phase, Doppler, GPS L1 + L2)
//     from gnss::ObservableSimulator through sim::VehicleReceiver at the cooperative rate: one
//     sky (constellation, atmosphere, shared orbit / clock errors keyed by time) for every
//     vehicle of the run, receiver noise and ambiguities seeded per vehicle; the scenario's
//     broadcast orbits; its position at the cooperative rate, on the scenario's epoch grid.
//     gnss/fix is RTKLIB's SPP on those observables, as a real receiver's service makes it.
//     The chief's gnss/raw carries the measurement-level L1 pseudoranges its estimator's tight
//     coupling fuses (as the batch runner does); its own carrier-phase epochs feed the CDGNSS
//     engine in-process.
//   --source ubx:FILE|rtcm3:FILE|rinex:OBS[,NAV]|serial:DEV[@BAUD]|tcp:HOST:PORT: every decoded
//     epoch -> gnss/raw, every ephemeris -> gnss/ephemeris, an RTKLIB SPP fix per epoch ->
//     gnss/fix with its covariance. Recorded sources replay at their own epoch pacing on the
//     run clock (--replay-speed); live links reconnect with backoff. Corrupt bytes are counted
//     (decoder counters in vehicle/status and the closing summary), never fatal.
//   --cdgnss (the chief): subscribes to every other vehicle's gnss/raw, discovers deputies from
//     the data, runs gnss::CdgnssEngine (moving base, one RTKLIB rtk_t per deputy, created on
//     its first epoch, dropped after --engine-timeout without epochs) and publishes
//     coopnav/cdgnss/baseline per fixed or float solution. With a real receiver the engine's
//     navigation data is the chief's own (its decoder's or RINEX files') completed by the
//     deputies' gnss/ephemeris. --baseline measurement (simulation only) publishes the
//     scenario's measurement-level baselines instead, paired with deputies' gnss/fix.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/status_counters.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/services/gnss/cdgnss_node.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/sim/raw_observables.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "receiver_source.hpp"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

using namespace coopnav::services;  // raw_messages.hpp: conversions at the bus edge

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
  bool clock_given = false;
  std::string source = "sim";
  std::string format = "ubx";  // serial and tcp sources
  double replay_speed = 1.0;   // recorded sources: data seconds per wall second; 0: as fast as possible
  bool replay_speed_given = false;
  int week = 0;                // RTCM 3 logs: GPS week of the recording (0: from --clock or the computer)
  std::string systems = "GE";  // real receivers: constellations of SPP and CDGNSS
  std::string assist_nav;      // real receivers: RINEX navigation files known before the first epoch
  int frequencies = 2;         // real receivers: CDGNSS on L1 (1) or L1 + L2 (2)
  double status_period_s = 1.0;
  bool cdgnss = false;
  std::string baseline = "engine";  // engine | measurement
  double pairing_wait_s = 0.4;
  double engine_timeout_s = 2.0;
  bool engine_timeout_given = false;
  int max_deputies = 32;
  bool trace = false;
};

std::int64_t ms_key(std::int64_t t_ns) { return (t_ns + 500'000) / 1'000'000; }

// ECEF -> local NED at (lat, lon).
Eigen::Matrix3d C_ne(double lat_rad, double lon_rad) {
  const double sp = std::sin(lat_rad), cp = std::cos(lat_rad), sl = std::sin(lon_rad), cl = std::cos(lon_rad);
  Eigen::Matrix3d C;
  C << -sp * cl, -sp * sl, cp, -sl, cl, 0.0, -cp * cl, -cp * sl, -sp;
  return C;
}

unsigned long long ull(std::uint64_t v) { return static_cast<unsigned long long>(v); }

// The chief's CDGNSS service (services/gnss) in this process, and its log lines.
class ChiefCdgnss {
 public:
  // origin_ns: printed times are relative to it (the scenario's start, or the run's).
  ChiefCdgnss(bus::Bus& bus, const GnssOptions& go, gnss::NavigationData& nav,
              const gnss::CdgnssOptions& options, bool take_ephemerides, std::int64_t stale_after_ns,
              std::int64_t origin_ns)
      : go_(go),
        origin_ns_(origin_ns),
        core_(nav, config(go, options, stale_after_ns)),
        node_(bus, core_, node_options(go, take_ephemerides)) {}

  void own_epoch(const gnss::ObservationEpoch& e) { node_.own_epoch(e); }
  void own_published(std::int64_t t_gps_ns, std::size_t satellites) {
    node_.own_published(t_gps_ns, satellites);
  }

  void step(std::int64_t now_ns) {
    for (const auto& b : node_.poll(now_ns))
      if (go_.trace)
        std::printf("trace baseline %s %lld %lld\n", b.deputy.c_str(),
                    static_cast<long long>(ms_key(b.baseline.t_gps_ns)),
                    static_cast<long long>(swarm::unix_now_ns()));
    for (const auto& e : core_.take_events()) {
      const double t_s = static_cast<double>(e.t_gps_ns - origin_ns_) * 1e-9;
      if (e.kind == gnss_service::DeputyEvent::Kind::created)
        std::printf("cdgnss: engine created for %s at t=%.1f s\n", e.deputy.c_str(), t_s);
      else if (e.kind == gnss_service::DeputyEvent::Kind::dropped)
        std::printf("cdgnss: engine dropped for %s at t=%.1f s (no epoch for %.1f s; %llu baselines)\n",
                    e.deputy.c_str(), t_s, static_cast<double>(e.silent_ns) * 1e-9, ull(e.baselines));
      else
        std::printf("cdgnss: %s ignored: %d deputies already (--max-deputies)\n", e.deputy.c_str(),
                    go_.max_deputies);
      std::fflush(stdout);
    }
  }

  std::uint64_t baselines() const { return node_.published(); }
  std::uint64_t engines_created() const { return core_.engines_created(); }
  std::uint64_t engines_dropped() const { return core_.engines_dropped(); }
  std::uint64_t ephemerides_merged() const { return core_.ephemerides_merged(); }
  std::uint64_t ionosphere_sets_merged() const { return core_.ionosphere_sets_merged(); }
  std::string status_line() const { return node_.status_line(); }

  void print_summary(std::int64_t now_ns) {
    node_.publish_status(now_ns, true);
    for (const auto& s : core_.summaries()) {
      const gnss::DeputyHealth& h = s.health;
      std::printf(
          "cdgnss: %s: %llu epochs, %llu solved (%llu fixed, %llu float), %llu failed, %llu unmatched, %llu "
          "rejected "
          "signals, %llu resets, %llu baselines published\n",
          s.deputy.c_str(), ull(h.epochs_received), ull(h.epochs_solved), ull(h.epochs_fixed),
          ull(h.epochs_float), ull(h.epochs_failed), ull(h.unmatched_epochs), ull(h.rejected_signals),
          ull(h.resets), ull(s.baselines));
    }
    std::string reasons;
    const gnss_service::ReasonCounts rejections = node_.all_rejections();
    for (const auto& [id, n] : rejections.all())
      reasons += (reasons.empty() ? " " : ", ") + id + " " + std::to_string(n);
    std::printf("cdgnss: rejected:%s\n", reasons.empty() ? " nothing" : reasons.c_str());
  }

 private:
  static gnss_service::CdgnssConfig config(const GnssOptions& go, const gnss::CdgnssOptions& options,
                                           std::int64_t stale_ns) {
    gnss_service::CdgnssConfig c;
    c.chief = go.service.vehicle;
    c.engine = options;
    c.max_deputies = go.max_deputies;
    c.engine_timeout_ns = static_cast<std::int64_t>(go.engine_timeout_s * 1e9);
    c.stale_after_ns = stale_ns;
    return c;
  }
  static gnss_service::CdgnssNodeOptions node_options(const GnssOptions& go, bool take_ephemerides) {
    gnss_service::CdgnssNodeOptions o;
    o.software_version = COOPNAV_VERSION;
    o.take_ephemerides = take_ephemerides;
    o.status_interval_s = go.status_period_s;
    return o;
  }

  const GnssOptions& go_;
  std::int64_t origin_ns_;
  gnss_service::CdgnssCore core_;
  gnss_service::CdgnssNode node_;
};

bus::PeerHandler print_peer_events(std::mutex& mutex) {
  return [&mutex](const bus::PeerEvent& e) {
    std::lock_guard lock(mutex);
    std::printf("gnss: peer %s %s (%s)\n", e.vehicle.c_str(), std::string(bus::to_string(e.change)).c_str(),
                std::string(bus::to_string(e.reason)).c_str());
    std::fflush(stdout);
  };
}

void fill_fix(const gnss::SppFix& s, v1::GnssFix& fix);

int run_gnss_sim(const GnssOptions& go) {
  const swarm::ServiceOptions& opt = go.service;
  const bool cdgnss = go.cdgnss;
  const bool engine_mode = go.baseline == "engine";
  const double pairing_wait_s = go.pairing_wait_s, engine_timeout_s = go.engine_timeout_s;
  swarm::install_stop_handlers();
  if (opt.scenario.empty()) {
    std::fprintf(stderr, "gnss: --source sim needs --scenario\n");
    return 2;
  }
  const sim::Scenario probe = sim::load_scenario(opt.scenario);
  const sim::VehicleSpec* me_probe = nullptr;
  for (const auto& v : probe.vehicles)
    if (v.id == opt.vehicle) me_probe = &v;
  if (me_probe == nullptr) {
    std::fprintf(stderr, "gnss: vehicle '%s' is not in scenario %s\n", opt.vehicle.c_str(),
                 opt.scenario.c_str());
    return 2;
  }
  const bool chief = me_probe->role == sim::Role::chief;
  if (cdgnss && !chief) {
    std::fprintf(stderr, "gnss: --cdgnss runs on the chief; '%s' is a deputy in the scenario\n",
                 opt.vehicle.c_str());
    return 2;
  }
  // The chief's measurement-level streams: its estimator's pseudoranges (and the baselines of
  // --baseline measurement). A deputy needs none.
  const swarm::SimContext ctx = swarm::load_sim(opt, chief);
  std::set<std::string> scenario_deputies;
  for (const auto* d : ctx.scenario.deputies()) scenario_deputies.insert(d->id);
  sim::VehicleReceiver receiver(ctx.scenario, *ctx.nav, ctx.seed, opt.vehicle);

  bus::Bus bus(swarm::bus_options(opt, ctx.clock, opt.vehicle));
  bus::Publisher<v1::GnssFix> fix_pub(bus, bus::topic::gnss_fix);
  bus::Publisher<v1::GnssRawEpoch> raw_pub(bus, bus::topic::gnss_raw);
  bus::Publisher<v1::GnssEphemeris> eph_pub(bus, bus::topic::gnss_ephemeris);
  std::unique_ptr<bus::Publisher<v1::CdgnssBaseline>> baseline_pub;
  DeputyEpochs heard;
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix_sub;
  gnss::NavigationData engine_nav;
  std::unique_ptr<ChiefCdgnss> engine;
  std::mutex event_mutex;
  const bus::PeerHandler on_peer = print_peer_events(event_mutex);
  if (cdgnss) {
    if (engine_mode) {
      for (const auto& e : ctx.nav->ephemerides()) engine_nav.add(e);
      engine_nav.copy_ionosphere_utc(*ctx.nav);
      // Simulated deputies publish as they observe: an epoch older than the engine timeout plus
      // the chief epochs the engine buffers could not pair any more; it is refused as stale.
      const gnss::CdgnssOptions engine_options = sim::cdgnss_engine_options(ctx.scenario);
      const double stale_s =
          engine_timeout_s + engine_options.buffered_epochs / ctx.scenario.cooperative.rate_hz;
      engine = std::make_unique<ChiefCdgnss>(bus, go, engine_nav, engine_options, false,
                                             static_cast<std::int64_t>(stale_s * 1e9), ctx.t0_gps_ns);
    } else {
      baseline_pub = std::make_unique<bus::Publisher<v1::CdgnssBaseline>>(bus, bus::topic::cdgnss_baseline);
      fix_sub = std::make_unique<bus::Subscription<v1::GnssFix>>(
          bus, bus::topic::gnss_fix,
          [&](const v1::GnssFix& f, const bus::SampleMeta& meta) {
            if (meta.vehicle == opt.vehicle) return;
            heard.add(std::string(meta.vehicle), f.header().t_gps_ns());
          },
          on_peer);
    }
  }
  std::printf("gnss: %s (%s%s) on %s domain %d, clock %s, source sim\n", opt.vehicle.c_str(),
              chief ? "chief" : "deputy",
              cdgnss ? (engine_mode ? ", cdgnss engine" : ", cdgnss measurement level") : "", opt.dds.c_str(),
              opt.domain, ctx.clock.spec().c_str());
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
      if (it == nearest.end() ||
          std::llabs(k->toe_gps_ns - ctx.t0_gps_ns) < std::llabs(it->second.toe_gps_ns - ctx.t0_gps_ns))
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
    for (const gnss::IonosphereUtc& p : ctx.nav->ionosphere_utc()) {
      m.Clear();
      m.mutable_header()->set_t_gps_ns(std::max(ctx.t0_gps_ns, ctx.clock.now_gps_ns()));
      m.mutable_header()->set_source("sim-gnss");
      to_message(p, m);
      if (eph_pub.publish(m, ionosphere_utc_key(p.constellation)) == bus::PublishResult::ok) ++ephemerides;
    }
  }

  const double fix_dt = 1.0 / ctx.scenario.cooperative.rate_hz;
  const double t_start = std::max(0.0, ctx.now_s());
  // The scenario's cooperative epoch grid (k / rate): the epochs a CDGNSS engine pairs.
  long k_obs = static_cast<long>(std::floor(t_start * ctx.scenario.cooperative.rate_hz)) + 1;
  const auto& raw = ctx.streams.gnss;
  const auto& coop = ctx.streams.cooperative;
  std::size_t i_raw = 0, i_coop = 0;
  while (i_raw < raw.size() && raw[i_raw].t_s < t_start) ++i_raw;
  while (i_coop < coop.size() && coop[i_coop].t_s < t_start) ++i_coop;

  // --baseline measurement: one pairing state per deputy seen.
  struct Paired {
    std::uint64_t baselines = 0, unpaired = 0;
    std::int64_t last_paired_ns = 0;
  };
  std::map<std::string, Paired> paired;
  std::uint64_t fixes = 0, spp_failed = 0, raws = 0, observed = 0, baselines = 0, unknown_deputy = 0,
                engines_created = 0, engines_dropped = 0;
  const double pr_sigma = ctx.scenario.gnss.pseudorange_sigma_m;
  v1::GnssFix fix;
  v1::GnssRawEpoch epoch;
  v1::CdgnssBaseline b;

  while (!swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s + pairing_wait_s + 0.5) break;
    // Raw observables on the cooperative grid: a deputy publishes them, the chief's feed its engine.
    for (;; ++k_obs) {
      const double t_obs = static_cast<double>(k_obs) * fix_dt;
      if (t_obs > now || t_obs > ctx.scenario.duration_s + 1e-9) break;
      const gnss::ObservationEpoch e = receiver.observe(t_obs);
      ++observed;
      // gnss/fix as a real receiver service makes it: RTKLIB's SPP on this epoch's observables
      // (metres of error and a covariance that says so), not the scenario's truth.
      if (const auto spp_fix = gnss::solve_spp(e, *ctx.nav)) {
        fill_fix(*spp_fix, fix);
        fix.mutable_header()->set_source("sim-gnss");
        fix.set_solver("rtklib-pntpos (simulated observables)");
        if (fix_pub.publish(fix) == bus::PublishResult::ok) ++fixes;
      } else {
        ++spp_failed;
      }
      if (chief) {
        if (engine) engine->own_epoch(e);
        continue;
      }
      epoch.Clear();
      to_message(e, epoch);
      epoch.mutable_header()->set_source("sim-gnss");
      epoch.set_receiver_model("coopnav ObservableSimulator");
      if (raw_pub.publish(epoch) == bus::PublishResult::ok) {
        ++raws;
        if (go.trace)
          std::printf("trace raw %s %lld %lld\n", opt.vehicle.c_str(),
                      static_cast<long long>(ms_key(e.t_gps_ns)),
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
        if (engine)
          engine->own_published(epoch.header().t_gps_ns(), static_cast<std::size_t>(epoch.satellites_size()));
        if (raw_pub.publish(epoch) == bus::PublishResult::ok) ++raws;
      }
    }
    if (engine) {
      engine->step(ctx.gps_ns_at(now));
    } else if (baseline_pub) {
      // Pair once the deputy's epoch had time to arrive.
      for (; i_coop < coop.size() && coop[i_coop].t_s <= now - pairing_wait_s; ++i_coop) {
        const auto& c = coop[i_coop];
        const std::int64_t t_ns = ctx.gps_ns_at(c.t_s);
        if (!heard.has(c.deputy_id, t_ns, 1'000'000)) {
          auto it = paired.find(c.deputy_id);
          if (it != paired.end()) ++it->second.unpaired;
          continue;
        }
        auto [it, created] = paired.try_emplace(c.deputy_id);
        if (created) {
          ++engines_created;
          std::printf("cdgnss: engine created for %s at t=%.1f s\n", c.deputy_id.c_str(), c.t_s);
          std::fflush(stdout);
        }
        Paired& e = it->second;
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
      for (auto it = paired.begin(); it != paired.end();) {
        const double silent_s =
            static_cast<double>(ctx.gps_ns_at(now - pairing_wait_s) - it->second.last_paired_ns) * 1e-9;
        if (silent_s > engine_timeout_s) {
          ++engines_dropped;
          std::printf("cdgnss: engine dropped for %s at t=%.1f s (no epoch for %.1f s; %llu baselines)\n",
                      it->first.c_str(), now, silent_s, ull(it->second.baselines));
          std::fflush(stdout);
          it = paired.erase(it);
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
    if (go.trace) std::fflush(stdout);
    swarm::nap_ms(go.trace ? 1 : 5);
  }
  if (engine) {
    baselines = engine->baselines();
    engines_created = engine->engines_created();
    engines_dropped = engine->engines_dropped();
  }
  std::printf(
      "gnss: %s done: %llu fixes (%llu epochs without SPP), %llu raw epochs published, %llu observed, %llu "
      "ephemerides, %llu baselines, engines created %llu dropped %llu\n",
      opt.vehicle.c_str(), ull(fixes), ull(spp_failed), ull(raws), ull(observed), ull(ephemerides),
      ull(baselines), ull(engines_created), ull(engines_dropped));
  if (engine) engine->print_summary(ctx.clock.now_gps_ns());
  return 0;
}

// Constellations from letters: G GPS, E Galileo, R GLONASS, C BeiDou, J QZSS.
bool parse_systems(const std::string& letters, bool& gps, bool& galileo, bool& glonass, bool& beidou,
                   bool& qzss) {
  gps = galileo = glonass = beidou = qzss = false;
  for (char c : letters) {
    switch (c) {
      case 'G':
        gps = true;
        break;
      case 'E':
        galileo = true;
        break;
      case 'R':
        glonass = true;
        break;
      case 'C':
        beidou = true;
        break;
      case 'J':
        qzss = true;
        break;
      default:
        return false;
    }
  }
  return !letters.empty();
}

void fill_fix(const gnss::SppFix& s, v1::GnssFix& fix) {
  fix.Clear();
  fix.mutable_header()->set_t_gps_ns(s.t_gps_ns);
  fix.set_status(v1::FIX_STATUS_SINGLE);
  fix.set_solver("rtklib-pntpos");
  fix.mutable_position()->set_lat_rad(s.lat_rad);
  fix.mutable_position()->set_lon_rad(s.lon_rad);
  fix.mutable_position()->set_height_m(s.height_m);
  set_vec(fix.mutable_r_ecef_m(), s.r_ecef_m);
  const Eigen::Matrix3d C = C_ne(s.lat_rad, s.lon_rad);
  set_cov(fix.mutable_position_cov_ned_m2(), C * s.cov_ecef_m2 * C.transpose());
  set_vec(fix.mutable_v_ned_mps(), C * s.v_ecef_mps);
  auto* clock = fix.add_clocks();
  clock->set_constellation(v1::CONSTELLATION_GPS);
  clock->set_bias_m(s.receiver_clock_bias_m);
  fix.set_satellites_used(static_cast<std::uint32_t>(s.satellites_used));
}

// A real receiver (recorded or live) on the bus.
int run_gnss_receiver(const GnssOptions& go) {
  const swarm::ServiceOptions& opt = go.service;
  swarm::install_stop_handlers();
  const gnss::ReceiverFormat live_format =
      go.format == "rtcm3" ? gnss::ReceiverFormat::rtcm3 : gnss::ReceiverFormat::ubx;
  const SourceSpec spec = parse_source(go.source, live_format);
  if (go.baseline != "engine") throw std::invalid_argument("--baseline measurement needs --source sim");
  if (go.replay_speed_given && go.clock_given)
    throw std::invalid_argument(
        "give --replay-speed or --clock, not both (the clock's RATE is the replay speed)");
  if (go.replay_speed_given && !spec.replayed())
    throw std::invalid_argument("--replay-speed applies to recorded sources, not to " + spec.describe());
  gnss::SppOptions spp;
  if (!parse_systems(go.systems, spp.gps, spp.galileo, spp.glonass, spp.beidou, spp.qzss))
    throw std::invalid_argument("--systems: '" + go.systems + "' is not a set of G, E, R, C, J");
  gnss::CdgnssOptions cdgnss_options;
  cdgnss_options.mode = gnss::CdgnssMode::moving_base;
  cdgnss_options.frequencies = go.frequencies;
  cdgnss_options.gps = spp.gps;
  cdgnss_options.galileo = spp.galileo;
  cdgnss_options.glonass = spp.glonass;
  cdgnss_options.beidou = spp.beidou;
  cdgnss_options.qzss = spp.qzss;

  // RTCM 3 carries only the time of week: a replayed log needs the week from the clock's START.
  gnss::GpsTimeNs approx_ns = go.week > 0 ? gnss::gps_time_from_week_tow(go.week, 3.5 * 86400.0) : 0;
  if (go.clock_given && approx_ns == 0) {
    try {
      const swarm::RunClock probe = swarm::RunClock::parse(opt.clock, 1);
      if (probe.simulated() && probe.start_gps_ns() > 1) approx_ns = probe.start_gps_ns();
    } catch (const std::invalid_argument&) {
      // reported below, with the data's first epoch as the default START
    }
  }
  std::mutex print_mutex;
  ReceiverSource source(spec, go.cdgnss ? 2 : 1, approx_ns, [&](const std::string& text) {
    std::lock_guard lock(print_mutex);
    std::printf("gnss: source %s\n", text.c_str());
    std::fflush(stdout);
  });
  const std::optional<gnss::GpsTimeNs> first_ns = source.first_epoch_gps_ns();
  if (spec.replayed() && !first_ns)
    throw std::runtime_error(spec.describe() + ": no observation epoch in the file");

  // The run clock: recorded data replays on it (epoch t goes out when the clock reaches t);
  // live data goes out as it arrives.
  const swarm::ReplayClock clock(opt.clock, go.clock_given, go.replay_speed,
                                 spec.replayed() ? first_ns : std::optional<gnss::GpsTimeNs>{});
  const bool as_fast_as_possible = clock.as_fast_as_possible();
  const bus::BusOptions bus_opts = clock.bus_options(opt);
  auto now_ns = [&clock] { return clock.now_gps_ns(); };

  // --nav: an assisted start. A receiver decodes an ephemeris 18-30 s after it locks on a
  // satellite; broadcast orbits known beforehand (a daily RINEX file, A-GNSS, the last session)
  // give SPP and the vehicle's estimator every satellite from the first epoch.
  std::optional<gnss::NavigationData> assisted;  // read before joining the bus: a bad file exits first
  if (!go.assist_nav.empty()) {
    std::vector<std::string> paths;
    for (std::size_t b = 0; b <= go.assist_nav.size();) {
      const std::size_t e = std::min(go.assist_nav.find(',', b), go.assist_nav.size());
      if (e > b) paths.push_back(go.assist_nav.substr(b, e - b));
      b = e + 1;
    }
    assisted = gnss::NavigationData::from_rinex(paths);
    if (assisted->ephemeris_count() == 0)
      throw std::runtime_error("--nav " + go.assist_nav + ": no ephemeris in the file(s)");
  }
  bus::Bus bus(bus_opts);
  bus::Publisher<v1::GnssFix> fix_pub(bus, bus::topic::gnss_fix);
  bus::Publisher<v1::GnssRawEpoch> raw_pub(bus, bus::topic::gnss_raw);
  bus::Publisher<v1::GnssEphemeris> eph_pub(bus, bus::topic::gnss_ephemeris);
  bus::Publisher<v1::VehicleStatus> status_pub(bus, bus::topic::vehicle_status);

  // The navigation data SPP and the CDGNSS engine use: this receiver's ephemerides (all of a
  // RINEX replay's navigation files at once, as a batch run has them) and, on the chief, the
  // deputies' gnss/ephemeris for satellites it has not decoded yet.
  gnss::NavigationData nav;
  if (spec.kind == SourceSpec::Kind::rinex && source.navigation() != nullptr) {
    for (const auto& e : source.navigation()->ephemerides()) nav.add(e);
    nav.copy_ionosphere_utc(*source.navigation());
  }
  if (assisted) {
    for (const auto& e : assisted->ephemerides()) nav.add(e);
    nav.copy_ionosphere_utc(*assisted);
  }
  std::unique_ptr<ChiefCdgnss> chief;
  const bus::PeerHandler on_peer = print_peer_events(print_mutex);
  (void)on_peer;
  if (go.cdgnss)
    chief =
        std::make_unique<ChiefCdgnss>(bus, go, nav, cdgnss_options, true, 0, first_ns ? *first_ns : now_ns());

  {
    std::lock_guard lock(print_mutex);
    std::printf("gnss: %s (%s%s) on %s domain %d, clock %s, source %s%s\n", opt.vehicle.c_str(),
                go.cdgnss ? "chief" : "vehicle", go.cdgnss ? ", cdgnss engine" : "", opt.dds.c_str(),
                opt.domain, clock.describe().c_str(), spec.describe().c_str(),
                first_ns ? (", first epoch " + std::to_string(*first_ns)).c_str() : "");
    std::fflush(stdout);
  }

  const std::string source_name = spec.kind == SourceSpec::Kind::rinex ? "rinex" : "receiver";
  const std::string model = spec.describe();
  std::uint64_t raws = 0, fixes = 0, spp_failed = 0, ephemerides = 0, ephemerides_merged = 0,
                eph_unusable = 0;
  std::uint64_t last_iono_updates = 0;
  v1::GnssRawEpoch raw_msg;
  v1::GnssFix fix_msg;
  v1::GnssEphemeris eph_msg;
  v1::VehicleStatus status;
  const std::int64_t started_unix_ns = swarm::unix_now_ns();

  auto on_ephemeris = [&](const gnss::Ephemeris& e) {
    if (!nav.add(e)) {
      ++eph_unusable;
      return;
    }
    eph_msg.Clear();
    eph_msg.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_ns()));
    eph_msg.mutable_header()->set_source(source_name);
    to_message(e, eph_msg);
    if (eph_pub.publish(eph_msg, ephemeris_key(e)) == bus::PublishResult::ok) ++ephemerides;
  };
  // This receiver's own ionosphere/UTC parameters, each constellation's when it changes.
  std::map<gnss::Constellation, gnss::IonosphereUtc> iono_published;
  std::uint64_t iono_sets_published = 0, iono_sets_merged = 0;
  auto publish_ionosphere_utc = [&](const gnss::NavigationData& own) {
    for (const gnss::IonosphereUtc& p : own.ionosphere_utc()) {
      const auto it = iono_published.find(p.constellation);
      if (it != iono_published.end() && it->second == p) continue;
      eph_msg.Clear();
      eph_msg.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_ns()));
      eph_msg.mutable_header()->set_source(source_name);
      to_message(p, eph_msg);
      if (eph_pub.publish(eph_msg, ionosphere_utc_key(p.constellation)) != bus::PublishResult::ok) continue;
      iono_published[p.constellation] = p;
      ++iono_sets_published;
    }
  };
  if (spec.kind == SourceSpec::Kind::rinex && source.navigation() != nullptr)
    publish_ionosphere_utc(*source.navigation());
  std::uint64_t assisted_published = 0;
  if (assisted) {
    // Latched per satellite and message: of each, the ephemeris nearest the first epoch.
    const gnss::GpsTimeNs t_ref = first_ns ? *first_ns : now_ns();
    std::map<std::string, gnss::Ephemeris> nearest;
    auto reference_ns = [](const gnss::Ephemeris& e) {
      return std::visit([](const auto& k) -> std::int64_t { return k.toe_gps_ns; }, e);
    };
    for (const auto& e : assisted->ephemerides()) {
      const std::string key = ephemeris_key(e);
      const auto it = nearest.find(key);
      // The nearest record, as RTKLIB selects; for Galileo the nearest whose reference time has
      // come (RTKLIB refuses a Galileo record before its toe, and the topic keeps one per key).
      const bool galileo = key.rfind('E', 0) == 0;
      auto better = [&](const gnss::Ephemeris& a, const gnss::Ephemeris& b) {
        const bool a_due = reference_ns(a) <= t_ref, b_due = reference_ns(b) <= t_ref;
        if (galileo && a_due != b_due) return a_due;
        return std::llabs(reference_ns(a) - t_ref) < std::llabs(reference_ns(b) - t_ref);
      };
      if (it == nearest.end() || better(e, it->second)) nearest.insert_or_assign(key, e);
    }
    for (const auto& [key, e] : nearest) {
      eph_msg.Clear();
      eph_msg.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_ns()));
      eph_msg.mutable_header()->set_source("assisted");
      to_message(e, eph_msg);
      if (eph_pub.publish(eph_msg, key) == bus::PublishResult::ok) ++assisted_published;
    }
    publish_ionosphere_utc(*assisted);
    std::lock_guard lock(print_mutex);
    std::printf("gnss: assisted start: %zu ephemerides from %s, %llu published on gnss/ephemeris\n",
                assisted->ephemeris_count(), go.assist_nav.c_str(), ull(assisted_published));
    std::fflush(stdout);
  }
  auto on_epoch = [&](const gnss::ObservationEpoch& e) {
    clock.handed_over(e.t_gps_ns);
    if (chief) chief->own_epoch(e);
    raw_msg.Clear();
    to_message(e, raw_msg);
    raw_msg.mutable_header()->set_source(source_name);
    raw_msg.set_receiver_model(model);
    if (chief)
      chief->own_published(raw_msg.header().t_gps_ns(), static_cast<std::size_t>(raw_msg.satellites_size()));
    if (raw_pub.publish(raw_msg) == bus::PublishResult::ok) {
      ++raws;
      if (go.trace)
        std::printf("trace raw %s %lld %lld\n", opt.vehicle.c_str(),
                    static_cast<long long>(ms_key(e.t_gps_ns)), static_cast<long long>(swarm::unix_now_ns()));
    }
    const auto s = gnss::solve_spp(e, nav, spp);
    if (!s) {
      ++spp_failed;
      return;
    }
    fill_fix(*s, fix_msg);
    fix_msg.mutable_header()->set_source(source_name);
    if (fix_pub.publish(fix_msg) == bus::PublishResult::ok) ++fixes;
  };

  auto counters_line = [&]() {
    const SourceCounters c = source.counters();
    char text[512];
    std::snprintf(text, sizeof text,
                  "decoder: %llu bytes, %llu epochs, %llu ephemerides, %llu decode errors, %llu backwards "
                  "epochs, %llu rejected "
                  "signals, %llu empty epochs; link: %llu connects, %llu disconnects",
                  ull(c.decoder.bytes), ull(c.decoder.epochs), ull(c.decoder.ephemerides),
                  ull(c.decoder.decode_errors), ull(c.decoder.backwards_epochs),
                  ull(c.decoder.rejected_signals), ull(c.decoder.empty_epochs), ull(c.connects),
                  ull(c.disconnects));
    return std::string(text);
  };
  auto publish_status = [&](v1::ServiceState state) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "published: %llu raw epochs, %llu fixes (%llu epochs without SPP), %llu ephemerides",
                  ull(raws), ull(fixes), ull(spp_failed), ull(ephemerides));
    status.Clear();
    status.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_ns()));
    status.mutable_header()->set_source("gnss");
    status.set_service("gnss");
    status.set_role(go.cdgnss ? v1::VEHICLE_ROLE_CHIEF : v1::VEHICLE_ROLE_DEPUTY);
    status.set_state(state);
    status.set_software_version(COOPNAV_VERSION);
    status.set_dds_vendor(opt.dds);
    status.set_uptime_ns(swarm::unix_now_ns() - started_unix_ns);
    bus::fill_status_counters(bus.counters(), status);
    status.add_messages("source " + spec.describe());
    status.add_messages(counters_line());
    status.add_messages(text);
    if (chief) status.add_messages(chief->status_line());
    status_pub.publish(status, "gnss");
    std::lock_guard lock(print_mutex);
    std::printf("gnss: status %s; %s\n", counters_line().c_str(), text);
    std::fflush(stdout);
  };

  const std::int64_t duration_ns = opt.duration_s > 0.0 ? static_cast<std::int64_t>(opt.duration_s * 1e9) : 0;
  const std::int64_t period_ns = static_cast<std::int64_t>(go.status_period_s * 1e9);
  std::int64_t next_status_ns = swarm::unix_now_ns();
  std::optional<std::int64_t> ended_unix_ns;  // the replay ended: linger for in-flight data
  // After a replay: the chief waits for its deputies' last epochs, everyone for reliable delivery.
  const std::int64_t linger_ns = go.cdgnss ? 2'000'000'000 : 1'000'000'000;
  while (!swarm::stop_requested()) {
    if (!ended_unix_ns) {
      const std::int64_t due = as_fast_as_possible ? std::numeric_limits<std::int64_t>::max() : now_ns();
      const bool more = source.poll(due, chief ? 5 : 20, on_epoch, on_ephemeris);
      if (!more) ended_unix_ns = swarm::unix_now_ns();
      if (duration_ns > 0 && first_ns && now_ns() - *first_ns > duration_ns)
        ended_unix_ns = swarm::unix_now_ns();
      if (duration_ns > 0 && !first_ns && swarm::unix_now_ns() - started_unix_ns > duration_ns)
        ended_unix_ns = swarm::unix_now_ns();
      const std::uint64_t iono = source.counters().decoder.ionosphere_updates;
      if (iono != last_iono_updates && source.navigation() != nullptr) {
        nav.copy_ionosphere_utc(*source.navigation());
        publish_ionosphere_utc(*source.navigation());
        last_iono_updates = iono;
      }
    } else {
      if (swarm::unix_now_ns() - *ended_unix_ns > linger_ns) break;
      swarm::nap_ms(5);
    }
    if (chief) {
      chief->step(now_ns());
    }
    if (swarm::unix_now_ns() >= next_status_ns) {
      publish_status(source.connected() ? v1::SERVICE_STATE_RUNNING : v1::SERVICE_STATE_DEGRADED);
      next_status_ns = swarm::unix_now_ns() + period_ns;
    }
    if (go.trace) std::fflush(stdout);
  }
  publish_status(v1::SERVICE_STATE_STOPPING);
  if (chief) {
    ephemerides_merged = chief->ephemerides_merged();
    iono_sets_merged = chief->ionosphere_sets_merged();
  }
  std::printf(
      "gnss: %s done: source %s: %llu raw epochs published, %llu fixes (%llu epochs without SPP), %llu "
      "ephemerides "
      "published (%llu unusable), %llu merged from deputies, %llu baselines, engines created %llu dropped "
      "%llu, "
      "%llu ionosphere/UTC sets published, %llu taken from deputies; %s\n",
      opt.vehicle.c_str(), spec.describe().c_str(), ull(raws), ull(fixes), ull(spp_failed), ull(ephemerides),
      ull(eph_unusable), ull(ephemerides_merged), ull(chief ? chief->baselines() : 0),
      ull(chief ? chief->engines_created() : 0), ull(chief ? chief->engines_dropped() : 0),
      ull(iono_sets_published), ull(iono_sets_merged), counters_line().c_str());
  if (chief) chief->print_summary(now_ns());
  return 0;
}

}  // namespace

void add_gnss_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<GnssOptions>();
  CLI::App* cmd = app.add_subcommand("gnss",
                                     "a vehicle's GNSS receiver (simulated, recorded or live) -> gnss/raw, "
                                     "gnss/ephemeris, gnss/fix; --cdgnss: cdgnss/baseline");
  swarm::add_service_options(*cmd, opt->service);
  cmd->get_option("--scenario")->required(false);
  cmd->add_option(
      "--source", opt->source,
      "sim (the scenario), ubx:FILE, rtcm3:FILE, rinex:OBS[,NAV...], serial:DEVICE[@BAUD] or tcp:HOST:PORT");
  cmd->add_option("--format", opt->format, "byte format of serial and tcp sources")
      ->check(CLI::IsMember({"ubx", "rtcm3"}));
  cmd->add_option(
         "--replay-speed", opt->replay_speed,
         "recorded sources: data seconds per wall second (default 1, real time); 0: as fast as possible")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--week", opt->week,
                  "RTCM 3 logs: GPS week of the recording (RTCM 3 carries only the time of week)")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--systems", opt->systems,
                  "real receivers: constellations for SPP and CDGNSS (G E R C J), default GE");
  cmd->add_option(
      "--nav", opt->assist_nav,
      "real receivers: RINEX navigation file(s), comma-separated, known before the first epoch (an assisted "
      "start: SPP and gnss/ephemeris have every satellite at once)");
  cmd->add_option("--frequencies", opt->frequencies, "real receivers: CDGNSS on L1 (1) or L1 + L2 (2)")
      ->check(CLI::Range(1, 2));
  cmd->add_option("--status-period", opt->status_period_s,
                  "real receivers: seconds between vehicle/status reports")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->add_flag(
      "--cdgnss", opt->cdgnss,
      "chief: run the CDGNSS engine on every deputy's gnss/raw and publish cdgnss/baseline per deputy");
  cmd->add_option(
         "--baseline", opt->baseline,
         "engine (RTKLIB on the raw observables) or measurement (the scenario's measurement-level baselines)")
      ->check(CLI::IsMember({"engine", "measurement"}));
  cmd->add_option("--pairing-wait", opt->pairing_wait_s,
                  "measurement level: simulated seconds to wait for a deputy epoch")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--engine-timeout", opt->engine_timeout_s,
                  "drop a deputy's engine after this many silent seconds of the run clock (default 2 "
                  "simulated, 10 with a real receiver)")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->add_option("--max-deputies", opt->max_deputies,
                  "engines at most (further vehicles are counted and ignored)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--trace", opt->trace,
                "print 'trace raw|baseline ID EPOCH_MS WALL_NS' per epoch (latency benchmark)");
  cmd->callback([&registry, opt, cmd] {
    opt->clock_given = cmd->count("--clock") > 0;
    opt->replay_speed_given = cmd->count("--replay-speed") > 0;
    opt->engine_timeout_given = cmd->count("--engine-timeout") > 0;
    registry.action = [opt] {
      try {
        if (opt->source == "sim") {
          if (!opt->assist_nav.empty())
            throw std::invalid_argument(
                "--nav is for real receivers; a simulation has its scenario's orbits");
          return run_gnss_sim(*opt);
        }
        if (!opt->engine_timeout_given) opt->engine_timeout_s = 10.0;
        return run_gnss_receiver(*opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "gnss: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
