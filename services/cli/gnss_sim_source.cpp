// The gnss service's simulated receiver: a scenario vehicle's raw observables (pseudorange,
// carrier phase, Doppler, GPS L1 + L2) from gnss::ObservableSimulator through
// sim::VehicleReceiver at the cooperative rate: one sky (constellation, atmosphere, shared orbit
// and clock errors keyed by time) for every vehicle of the run, receiver noise and ambiguities
// seeded per vehicle, on the scenario's epoch grid; the scenario's broadcast orbits. They reach
// the raw publisher core as a real receiver's epochs do. The chief's gnss/raw carries the
// measurement-level L1 pseudoranges its estimator's tight coupling fuses (as the batch runner
// does); its observed epochs stay in the process (SPP, its CDGNSS engine). --baseline
// measurement publishes the scenario's measurement-level baselines, paired with deputies'
// gnss/fix, instead of the engine's.
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/services/geometry_fields.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/sim/raw_observables.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "gnss_setup.hpp"

namespace coopnav::cli {
namespace {

using ull = unsigned long long;
using services::log_info;
using services::printf_string;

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
  std::set<std::string> deputies() const {
    std::lock_guard lock(mutex_);
    std::set<std::string> out;
    for (const auto& [id, q] : epochs_)
      if (!q.empty()) out.insert(id);
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::deque<std::int64_t>> epochs_;
};

class SimulatedFeed final : public GnssFeed {
 public:
  SimulatedFeed(const GnssOptions& go, swarm::SimContext ctx, bool chief)
      : go_(go),
        ctx_(std::move(ctx)),
        chief_(chief),
        receiver_(ctx_.scenario, *ctx_.nav, ctx_.seed, go.service.vehicle),
        fix_dt_s_(1.0 / ctx_.scenario.cooperative.rate_hz) {
    for (const auto* d : ctx_.scenario.deputies()) scenario_deputies_.insert(d->id);
    // A restarted process starts where the run is, on the scenario's cooperative epoch grid
    // (k / rate): the epochs a CDGNSS engine pairs.
    const double t_start = std::max(0.0, ctx_.now_s());
    k_obs_ = static_cast<long>(std::floor(t_start * ctx_.scenario.cooperative.rate_hz)) + 1;
    while (i_raw_ < ctx_.streams.gnss.size() && ctx_.streams.gnss[i_raw_].t_s < t_start) ++i_raw_;
    const auto& coop = ctx_.streams.cooperative;
    while (i_coop_ < coop.size() && coop[i_coop_].t_s < t_start) ++i_coop_;
  }

  const swarm::SimContext& context() const { return ctx_; }
  std::int64_t now_gps_ns() const override { return std::max(ctx_.t0_gps_ns, ctx_.clock.now_gps_ns()); }

  void start(bus::Bus& bus, gnss_service::RawPublisherCore& core) override {
    // The scenario's broadcast orbits, latched: per satellite the ephemeris nearest the start.
    core.add_navigation(*ctx_.nav);
    core.publish_nearest(*ctx_.nav, ctx_.t0_gps_ns, "sim-gnss");
    core.add_ionosphere_utc(*ctx_.nav);
    if (!go_.cdgnss || go_.baseline == "engine") return;
    baseline_pub_ = std::make_unique<bus::Publisher<v1::CdgnssBaseline>>(bus, bus::topic::cdgnss_baseline);
    fix_sub_ = std::make_unique<bus::Subscription<v1::GnssFix>>(
        bus, bus::topic::gnss_fix,
        [this](const v1::GnssFix& f, const bus::SampleMeta& meta) {
          if (meta.vehicle == go_.service.vehicle) return;
          heard_.add(std::string(meta.vehicle), f.header().t_gps_ns());
        },
        [](const bus::PeerEvent& e) {
          log_info("gnss", printf_string("peer %s %s (%s)", e.vehicle.c_str(),
                                         std::string(bus::to_string(e.change)).c_str(),
                                         std::string(bus::to_string(e.reason)).c_str()));
        });
  }

  bool pump(gnss_service::RawPublisherCore& core) override {
    const sim::Scenario& sc = ctx_.scenario;
    now_s_ = ctx_.now_s();
    if (now_s_ > sc.duration_s + go_.pairing_wait_s + 0.5) return false;
    // Raw observables on the cooperative grid: a deputy publishes them, the chief's stay in the
    // process (its SPP and its engine).
    for (;; ++k_obs_) {
      const double t_obs = static_cast<double>(k_obs_) * fix_dt_s_;
      if (t_obs > now_s_ || t_obs > sc.duration_s + 1e-9) break;
      ++observed_;
      core.add_epoch(receiver_.observe(t_obs), {.publish = !chief_, .solve = true});
    }
    if (!chief_) return true;
    // The chief's gnss/raw: the measurement-level L1 pseudoranges of its tight coupling.
    const auto& raw = ctx_.streams.gnss;
    for (; i_raw_ < raw.size() && raw[i_raw_].t_s <= now_s_; ++i_raw_) {
      gnss::ObservationEpoch e;
      e.t_gps_ns = ctx_.gps_ns_at(raw[i_raw_].t_s);
      e.receiver = 2;
      for (const auto& p : raw[i_raw_].satellites) {
        gnss::SatelliteObservation s;
        s.satellite = {gnss::Constellation::gps, p.prn};
        s.signals[0].rtklib_code = 1;  // L1C
        s.signals[0].pseudorange_m = p.pseudorange_m;
        s.signals[0].cn0_millidbhz = 45'000;
        e.satellites.push_back(s);
      }
      core.add_epoch(e, {.publish = true, .solve = false});
    }
    return true;
  }

  void after_poll(std::int64_t) override {
    if (baseline_pub_) pair_baselines();
  }
  void idle() override { swarm::nap_ms(go_.trace ? 1 : 5); }

  std::string summary(const gnss_service::RawPublisherNode& node, const gnss_service::RawPublisherCore& core,
                      const ChiefCdgnss* chief) const override {
    using Kind = gnss_service::EphemerisOut::Kind;
    const gnss_service::CdgnssCore* c = chief ? &chief->core() : nullptr;
    return printf_string(
        "%s done: %llu fixes (%llu epochs without SPP), %llu raw epochs published, %llu observed, %llu "
        "ephemerides, %llu baselines, engines created %llu dropped %llu",
        go_.service.vehicle.c_str(), ull(node.fixes_published()), ull(core.spp_failed()),
        ull(node.raw_published()), ull(observed_),
        ull(node.ephemerides_published(Kind::latched) + node.ephemerides_published(Kind::ionosphere_utc)),
        ull(chief ? chief->baselines() : baselines_), ull(c ? c->engines_created() : engines_created_),
        ull(c ? c->engines_dropped() : engines_dropped_));
  }

 private:
  // --baseline measurement: the scenario's baseline of each cooperative epoch, once the deputy's
  // epoch had time to arrive; a deputy's "engine" is created at its first pairing and dropped
  // after --engine-timeout without one.
  void pair_baselines() {
    const auto& coop = ctx_.streams.cooperative;
    for (; i_coop_ < coop.size() && coop[i_coop_].t_s <= now_s_ - go_.pairing_wait_s; ++i_coop_) {
      const auto& c = coop[i_coop_];
      const std::int64_t t_ns = ctx_.gps_ns_at(c.t_s);
      if (!heard_.has(c.deputy_id, t_ns, 1'000'000)) {
        auto it = paired_.find(c.deputy_id);
        if (it != paired_.end()) ++it->second.unpaired;
        continue;
      }
      auto [it, created] = paired_.try_emplace(c.deputy_id);
      if (created) {
        ++engines_created_;
        log_info("cdgnss", printf_string("engine created for %s at t=%.1f s", c.deputy_id.c_str(), c.t_s));
      }
      Paired& e = it->second;
      e.last_paired_ns = t_ns;
      b_.Clear();
      b_.mutable_header()->set_t_gps_ns(t_ns);
      b_.mutable_header()->set_source("cdgnss");
      b_.set_deputy(c.deputy_id);
      services::set_vector(b_.mutable_r_sd_ned_m(), c.r_sd_ned_m);
      services::set_covariance(b_.mutable_r_sd_cov_ned_m2(), c.cov_r_sd_ned_m2);
      b_.set_status(v1::FIX_STATUS_FIXED);
      b_.set_fix_ratio(1.0);
      b_.set_mode("moving-base (measurement level)");
      if (baseline_pub_->publish(b_, c.deputy_id) == bus::PublishResult::ok) {
        ++e.baselines;
        ++baselines_;
      }
    }
    // An engine whose deputy went silent is dropped (recreated if it comes back).
    for (auto it = paired_.begin(); it != paired_.end();) {
      const double silent_s =
          static_cast<double>(ctx_.gps_ns_at(now_s_ - go_.pairing_wait_s) - it->second.last_paired_ns) * 1e-9;
      if (silent_s > go_.engine_timeout_s) {
        ++engines_dropped_;
        log_info("cdgnss",
                 printf_string("engine dropped for %s at t=%.1f s (no epoch for %.1f s; %llu baselines)",
                               it->first.c_str(), now_s_, silent_s, ull(it->second.baselines)));
        it = paired_.erase(it);
      } else {
        ++it;
      }
    }
    for (const std::string& id : heard_.deputies())
      if (!scenario_deputies_.count(id) && !unknown_deputy_reported_) {
        log_info("cdgnss", id + " is not a deputy of the scenario; its epochs are not paired");
        unknown_deputy_reported_ = true;
      }
  }

  struct Paired {
    std::uint64_t baselines = 0, unpaired = 0;
    std::int64_t last_paired_ns = 0;
  };

  const GnssOptions& go_;
  swarm::SimContext ctx_;
  bool chief_;
  sim::VehicleReceiver receiver_;
  double fix_dt_s_;
  long k_obs_ = 0;
  std::size_t i_raw_ = 0, i_coop_ = 0;
  double now_s_ = 0.0;
  std::uint64_t observed_ = 0, baselines_ = 0, engines_created_ = 0, engines_dropped_ = 0;
  std::set<std::string> scenario_deputies_;
  bool unknown_deputy_reported_ = false;
  DeputyEpochs heard_;
  std::map<std::string, Paired> paired_;
  std::unique_ptr<bus::Publisher<v1::CdgnssBaseline>> baseline_pub_;
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix_sub_;
  v1::CdgnssBaseline b_;
};

}  // namespace

GnssSetup make_simulated_gnss_setup(const GnssOptions& go) {
  const swarm::ServiceOptions& opt = go.service;
  if (opt.scenario.empty()) throw std::invalid_argument("--source sim needs --scenario");
  const sim::Scenario probe = sim::load_scenario(opt.scenario);
  const sim::VehicleSpec* me = nullptr;
  for (const auto& v : probe.vehicles)
    if (v.id == opt.vehicle) me = &v;
  if (me == nullptr)
    throw std::runtime_error("vehicle '" + opt.vehicle + "' is not in scenario " + opt.scenario);
  const bool chief = me->role == sim::Role::chief;
  if (go.cdgnss && !chief)
    throw std::invalid_argument("--cdgnss runs on the chief; '" + opt.vehicle +
                                "' is a deputy in the scenario");
  const bool engine = go.cdgnss && go.baseline == "engine";
  // The chief's measurement-level streams: its estimator's pseudoranges (and the baselines of
  // --baseline measurement). A deputy needs none.
  auto feed = std::make_unique<SimulatedFeed>(go, swarm::load_sim(opt, chief), chief);
  const swarm::SimContext& ctx = feed->context();
  GnssSetup s;
  s.nav = std::make_unique<gnss::NavigationData>();
  s.node.software_version = COOPNAV_VERSION;
  s.node.source = "sim-gnss";
  s.node.receiver_model = chief ? "coopnav sim (measurement level)" : "coopnav ObservableSimulator";
  s.node.fix_solver = "rtklib-pntpos (simulated observables)";
  s.node.pseudorange_sigma_m = chief ? ctx.scenario.gnss.pseudorange_sigma_m : 0.0;
  s.node.chief = chief;
  s.node.status_interval_s = go.status_period_s;
  if (engine) {
    // Simulated deputies publish as they observe: an epoch older than the engine timeout plus
    // the chief epochs the engine buffers could not pair any more; it is refused as stale.
    ChiefSetup c;
    c.engine = sim::cdgnss_engine_options(ctx.scenario);
    const double stale_s = go.engine_timeout_s + c.engine.buffered_epochs / ctx.scenario.cooperative.rate_hz;
    c.stale_after_ns = static_cast<std::int64_t>(stale_s * 1e9);
    c.origin_ns = ctx.t0_gps_ns;
    s.chief = c;
  }
  s.bus = swarm::bus_options(opt, ctx.clock, opt.vehicle);
  s.started = printf_string("%s (%s%s) on %s domain %d, clock %s, source sim", opt.vehicle.c_str(),
                            chief ? "chief" : "deputy",
                            go.cdgnss ? (engine ? ", cdgnss engine" : ", cdgnss measurement level") : "",
                            opt.dds.c_str(), opt.domain, ctx.clock.spec().c_str());
  s.feed = std::move(feed);
  return s;
}

}  // namespace coopnav::cli
