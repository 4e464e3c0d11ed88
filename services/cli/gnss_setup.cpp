#include "gnss_setup.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "coopnav/services/log.hpp"
#include "receiver_source.hpp"

namespace coopnav::cli {
namespace {

using ull = unsigned long long;
using services::log_info;
using services::printf_string;

std::int64_t ms_key(std::int64_t t_ns) { return (t_ns + 500'000) / 1'000'000; }

gnss_service::CdgnssConfig cdgnss_config(const GnssOptions& go, const ChiefSetup& s) {
  gnss_service::CdgnssConfig c;
  c.chief = go.service.vehicle;
  c.engine = s.engine;
  c.max_deputies = go.max_deputies;
  c.engine_timeout_ns = static_cast<std::int64_t>(go.engine_timeout_s * 1e9);
  c.stale_after_ns = s.stale_after_ns;
  return c;
}

gnss_service::CdgnssNodeOptions cdgnss_node_options(const GnssOptions& go, const ChiefSetup& s) {
  gnss_service::CdgnssNodeOptions o;
  o.software_version = COOPNAV_VERSION;
  o.take_ephemerides = s.take_ephemerides;
  o.status_interval_s = go.status_period_s;
  return o;
}

// Constellations from letters: G GPS, E Galileo, R GLONASS, C BeiDou, J QZSS.
bool parse_systems(const std::string& letters, gnss::SppOptions& o) {
  o.gps = o.galileo = o.glonass = o.beidou = o.qzss = false;
  for (char c : letters) {
    bool* on = c == 'G'   ? &o.gps
               : c == 'E' ? &o.galileo
               : c == 'R' ? &o.glonass
               : c == 'C' ? &o.beidou
               : c == 'J' ? &o.qzss
                          : nullptr;
    if (on == nullptr) return false;
    *on = true;
  }
  return !letters.empty();
}

// A real receiver, recorded or live (receiver_source.hpp), on the run clock.
class ReceiverFeed final : public GnssFeed {
 public:
  ReceiverFeed(const GnssOptions& go, const SourceSpec& spec, gnss::GpsTimeNs approx_ns)
      : go_(go),
        source_(spec, go.cdgnss ? 2 : 1, approx_ns,
                [](const std::string& text) { log_info("gnss", "source " + text); }),
        first_ns_(source_.first_epoch_gps_ns()),
        clock_(go.service.clock, go.clock_given, go.replay_speed,
               spec.replayed() ? first_ns_ : std::optional<gnss::GpsTimeNs>{}) {
    if (spec.replayed() && !first_ns_)
      throw std::runtime_error(spec.describe() + ": no observation epoch in the file");
    // --nav: an assisted start. A receiver decodes an ephemeris 18-30 s after it locks on a
    // satellite; broadcast orbits known beforehand (a daily RINEX file, A-GNSS, the last session)
    // give SPP and the vehicle's estimator every satellite from the first epoch.
    if (!go.assist_nav.empty()) {
      std::vector<std::string> paths;
      for (std::size_t b = 0; b <= go.assist_nav.size();) {
        const std::size_t e = std::min(go.assist_nav.find(',', b), go.assist_nav.size());
        if (e > b) paths.push_back(go.assist_nav.substr(b, e - b));
        b = e + 1;
      }
      assisted_ = gnss::NavigationData::from_rinex(paths);
      if (assisted_->ephemeris_count() == 0)
        throw std::runtime_error("--nav " + go.assist_nav + ": no ephemeris in the file(s)");
    }
  }

  const swarm::ReplayClock& clock() const { return clock_; }
  std::optional<gnss::GpsTimeNs> first_ns() const { return first_ns_; }
  std::int64_t now_gps_ns() const override { return clock_.now_gps_ns(); }

  void start(bus::Bus&, gnss_service::RawPublisherCore& core) override {
    // The navigation data of SPP and the CDGNSS engine: a RINEX replay's navigation files at
    // once (as a batch run has them), the assisted start's; the decoder's as they come.
    const gnss::NavigationData* rinex =
        source_.spec().kind == SourceSpec::Kind::rinex ? source_.navigation() : nullptr;
    if (rinex) core.add_navigation(*rinex);
    if (assisted_) core.add_navigation(*assisted_);
    if (rinex) core.add_ionosphere_utc(*rinex);
    if (assisted_) {
      core.publish_nearest(*assisted_, first_ns_ ? *first_ns_ : now_gps_ns(), "assisted");
      core.add_ionosphere_utc(*assisted_);
    }
    core.set_receiver_connected(source_.connected());
  }

  bool pump(gnss_service::RawPublisherCore& core) override {
    const std::int64_t due =
        clock_.as_fast_as_possible() ? std::numeric_limits<std::int64_t>::max() : now_gps_ns();
    bool more = source_.poll(
        due, go_.cdgnss ? 5 : 20,
        [&](const gnss::ObservationEpoch& e) {
          clock_.handed_over(e.t_gps_ns);
          core.add_epoch(e);
        },
        [&](const gnss::Ephemeris& e) { core.add_ephemeris(e); });
    const double duration_s = go_.service.duration_s;
    const std::int64_t duration_ns = static_cast<std::int64_t>(duration_s * 1e9);
    if (duration_s > 0.0 && first_ns_ && now_gps_ns() - *first_ns_ > duration_ns) more = false;
    if (duration_s > 0.0 && !first_ns_ && swarm::unix_now_ns() - started_unix_ns_ > duration_ns) more = false;
    const SourceCounters c = source_.counters();
    if (c.decoder.ionosphere_updates != last_iono_updates_ && source_.navigation() != nullptr) {
      core.add_ionosphere_utc(*source_.navigation());
      last_iono_updates_ = c.decoder.ionosphere_updates;
    }
    core.set_receiver_connected(source_.connected());
    core.set_decoder_counters(c.decoder);
    return more;
  }

  std::vector<std::string> status_messages() const override {
    return {"source " + source_.spec().describe(), counters_line()};
  }
  std::string counters_line() const {
    const SourceCounters c = source_.counters();
    return printf_string(
        "decoder: %llu bytes, %llu epochs, %llu ephemerides, %llu decode errors, %llu backwards epochs, %llu "
        "rejected signals, %llu empty epochs; link: %llu connects, %llu disconnects",
        ull(c.decoder.bytes), ull(c.decoder.epochs), ull(c.decoder.ephemerides), ull(c.decoder.decode_errors),
        ull(c.decoder.backwards_epochs), ull(c.decoder.rejected_signals), ull(c.decoder.empty_epochs),
        ull(c.connects), ull(c.disconnects));
  }

  std::vector<std::string> started_lines(const gnss_service::RawPublisherNode& node) const override {
    if (!assisted_) return {};
    return {printf_string("assisted start: %zu ephemerides from %s, %llu published on gnss/ephemeris",
                          assisted_->ephemeris_count(), go_.assist_nav.c_str(),
                          ull(node.ephemerides_published(gnss_service::EphemerisOut::Kind::latched)))};
  }

  std::string summary(const gnss_service::RawPublisherNode& node, const gnss_service::RawPublisherCore& core,
                      const ChiefCdgnss* chief) const override {
    using Kind = gnss_service::EphemerisOut::Kind;
    const gnss_service::CdgnssCore* c = chief ? &chief->core() : nullptr;
    return printf_string(
        "%s done: source %s: %llu raw epochs published, %llu fixes (%llu epochs without SPP), %llu "
        "ephemerides "
        "published (%llu unusable), %llu merged from deputies, %llu baselines, engines created %llu dropped "
        "%llu, %llu ionosphere/UTC sets published, %llu taken from deputies; %s",
        go_.service.vehicle.c_str(), source_.spec().describe().c_str(), ull(node.raw_published()),
        ull(node.fixes_published()), ull(core.spp_failed()), ull(node.ephemerides_published(Kind::decoded)),
        ull(core.unusable_ephemerides()), ull(c ? c->ephemerides_merged() : 0),
        ull(chief ? chief->baselines() : 0), ull(c ? c->engines_created() : 0),
        ull(c ? c->engines_dropped() : 0), ull(node.ephemerides_published(Kind::ionosphere_utc)),
        ull(c ? c->ionosphere_sets_merged() : 0), counters_line().c_str());
  }

 private:
  const GnssOptions& go_;
  ReceiverSource source_;
  std::optional<gnss::GpsTimeNs> first_ns_;
  swarm::ReplayClock clock_;
  std::optional<gnss::NavigationData> assisted_;  // read before joining the bus: a bad file exits first
  std::uint64_t last_iono_updates_ = 0;
  std::int64_t started_unix_ns_ = swarm::unix_now_ns();
};

}  // namespace

void print_trace(const char* kind, const std::string& id, std::int64_t t_gps_ns) {
  std::printf("trace %s %s %lld %lld\n", kind, id.c_str(), static_cast<long long>(ms_key(t_gps_ns)),
              static_cast<long long>(swarm::unix_now_ns()));
}

ChiefCdgnss::ChiefCdgnss(bus::Bus& bus, const GnssOptions& go, gnss::NavigationData& nav,
                         const ChiefSetup& setup)
    : go_(go),
      origin_ns_(setup.origin_ns),
      core_(nav, cdgnss_config(go, setup)),
      node_(bus, core_, cdgnss_node_options(go, setup)) {}

void ChiefCdgnss::own(const gnss_service::RawPublisherOutput& published) {
  for (const auto& e : published.own) node_.own_epoch(e);
  for (const auto& e : published.raw) node_.own_published(e.t_gps_ns, e.satellites.size());
}

void ChiefCdgnss::step(std::int64_t now_gps_ns) {
  for (const auto& b : node_.poll(now_gps_ns))
    if (go_.trace) print_trace("baseline", b.deputy, b.baseline.t_gps_ns);
  for (const auto& e : core_.take_events()) {
    const double t_s = static_cast<double>(e.t_gps_ns - origin_ns_) * 1e-9;
    if (e.kind == gnss_service::DeputyEvent::Kind::created)
      log_info("cdgnss", printf_string("engine created for %s at t=%.1f s", e.deputy.c_str(), t_s));
    else if (e.kind == gnss_service::DeputyEvent::Kind::dropped)
      log_info(
          "cdgnss",
          printf_string("engine dropped for %s at t=%.1f s (no epoch for %.1f s; %llu baselines)",
                        e.deputy.c_str(), t_s, static_cast<double>(e.silent_ns) * 1e-9, ull(e.baselines)));
    else
      log_info("cdgnss", printf_string("%s ignored: %d deputies already (--max-deputies)", e.deputy.c_str(),
                                       go_.max_deputies));
  }
}

void ChiefCdgnss::print_summary(std::int64_t now_gps_ns) {
  node_.publish_status(now_gps_ns, true);
  for (const auto& s : core_.summaries()) {
    const gnss::DeputyHealth& h = s.health;
    log_info(
        "cdgnss",
        printf_string("%s: %llu epochs, %llu solved (%llu fixed, %llu float), %llu failed, %llu "
                      "unmatched, %llu rejected signals, %llu resets, %llu baselines published",
                      s.deputy.c_str(), ull(h.epochs_received), ull(h.epochs_solved), ull(h.epochs_fixed),
                      ull(h.epochs_float), ull(h.epochs_failed), ull(h.unmatched_epochs),
                      ull(h.rejected_signals), ull(h.resets), ull(s.baselines)));
  }
  std::string reasons;
  const gnss_service::ReasonCounts rejections = node_.all_rejections();
  for (const auto& [id, n] : rejections.all())
    reasons += (reasons.empty() ? " " : ", ") + id + " " + std::to_string(n);
  log_info("cdgnss", "rejected:" + (reasons.empty() ? std::string(" nothing") : reasons));
}

GnssSetup make_gnss_setup(const GnssOptions& go) {
  if (go.source == "sim") {
    if (!go.assist_nav.empty())
      throw std::invalid_argument("--nav is for real receivers; a simulation has its scenario's orbits");
    return make_simulated_gnss_setup(go);
  }
  const swarm::ServiceOptions& opt = go.service;
  const SourceSpec spec =
      parse_source(go.source, go.format == "rtcm3" ? gnss::ReceiverFormat::rtcm3 : gnss::ReceiverFormat::ubx);
  if (go.baseline != "engine") throw std::invalid_argument("--baseline measurement needs --source sim");
  if (go.replay_speed_given && go.clock_given)
    throw std::invalid_argument(
        "give --replay-speed or --clock, not both (the clock's RATE is the replay speed)");
  if (go.replay_speed_given && !spec.replayed())
    throw std::invalid_argument("--replay-speed applies to recorded sources, not to " + spec.describe());
  GnssSetup s;
  if (!parse_systems(go.systems, s.core.spp))
    throw std::invalid_argument("--systems: '" + go.systems + "' is not a set of G, E, R, C, J");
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
  auto feed = std::make_unique<ReceiverFeed>(go, spec, approx_ns);
  s.nav = std::make_unique<gnss::NavigationData>();
  const bool rinex = spec.kind == SourceSpec::Kind::rinex;
  s.node.software_version = COOPNAV_VERSION;
  s.node.source = rinex ? "rinex" : "receiver";
  s.node.receiver_model = spec.describe();
  s.node.chief = go.cdgnss;
  s.node.status_interval_s = 0.0;  // on the wall clock, with the log line
  s.status_period_ns = static_cast<std::int64_t>(go.status_period_s * 1e9);
  // After a replay: the chief waits for its deputies' last epochs, everyone for reliable delivery.
  s.linger_ns = go.cdgnss ? 2'000'000'000 : 1'000'000'000;
  if (go.cdgnss) {
    ChiefSetup c;
    c.engine.mode = gnss::CdgnssMode::moving_base;
    c.engine.frequencies = go.frequencies;
    c.engine.gps = s.core.spp.gps;
    c.engine.galileo = s.core.spp.galileo;
    c.engine.glonass = s.core.spp.glonass;
    c.engine.beidou = s.core.spp.beidou;
    c.engine.qzss = s.core.spp.qzss;
    c.take_ephemerides = true;
    c.origin_ns = feed->first_ns() ? *feed->first_ns() : feed->now_gps_ns();
    s.chief = c;
  }
  s.bus = feed->clock().bus_options(opt);
  const auto first = feed->first_ns();
  s.started =
      printf_string("%s (%s%s) on %s domain %d, clock %s, source %s%s", opt.vehicle.c_str(),
                    go.cdgnss ? "chief" : "vehicle", go.cdgnss ? ", cdgnss engine" : "", opt.dds.c_str(),
                    opt.domain, feed->clock().describe().c_str(), spec.describe().c_str(),
                    first ? (", first epoch " + std::to_string(*first)).c_str() : "");
  s.feed = std::move(feed);
  return s;
}

}  // namespace coopnav::cli
