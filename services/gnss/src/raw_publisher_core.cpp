#include "coopnav/services/gnss/raw_publisher_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include "coopnav/services/raw_messages.hpp"

namespace coopnav::gnss_service {

std::string_view to_string(RawPublisherPhase p) {
  switch (p) {
    case RawPublisherPhase::waiting_for_receiver:
      return "waiting_for_receiver";
    case RawPublisherPhase::publishing:
      return "publishing";
    case RawPublisherPhase::receiver_silent:
      return "receiver_silent";
  }
  return "unknown";
}

namespace {

bool finite(const gnss::SignalObservation& s) {
  return std::isfinite(s.pseudorange_m) && std::isfinite(s.carrier_phase_cycles) &&
         std::isfinite(s.doppler_hz) && std::isfinite(s.lock_time_s);
}

std::int64_t reference_ns(const gnss::Ephemeris& e) {
  return std::visit([](const auto& k) -> std::int64_t { return k.toe_gps_ns; }, e);
}

struct EpochItem {
  gnss::ObservationEpoch epoch;
  EpochUse use;
};
struct EphemerisItem {
  gnss::Ephemeris ephemeris;
};
struct NavigationItem {
  gnss::NavigationData known;
};
struct NearestItem {
  std::vector<EphemerisOut> latched;
};
struct IonosphereItem {
  gnss::NavigationData parameters;        // what NavigationData::copy_ionosphere_utc takes of the receiver's
  std::vector<gnss::IonosphereUtc> sets;  // every set it holds, for gnss/ephemeris
};
using Item = std::variant<EpochItem, EphemerisItem, NavigationItem, NearestItem, IonosphereItem>;

}  // namespace

struct RawPublisherCore::Impl {
  Impl(gnss::NavigationData& n, RawPublisherConfig c) : nav(n), config(std::move(c)) {}

  void epoch(EpochItem& item, std::int64_t now_ns) {
    gnss::ObservationEpoch& e = item.epoch;
    const EpochUse use = item.use;
    if (!use.publish && !use.solve) return;
    if (e.t_gps_ns <= 0) return refused.add("gnss.no_time_tag");
    const bool duplicate = (use.publish && have_published && e.t_gps_ns == last_published_ns) ||
                           (use.solve && have_solved && e.t_gps_ns == last_solved_ns);
    if (duplicate) return refused.add("gnss.duplicate_epoch");
    const bool backwards = (use.publish && have_published && e.t_gps_ns < last_published_ns) ||
                           (use.solve && have_solved && e.t_gps_ns < last_solved_ns);
    if (backwards) return refused.add("gnss.time_backwards");
    // Signals with a NaN or Inf field go; a satellite without signals goes; an epoch that had
    // satellites and has none left is refused. (An epoch the receiver sent empty passes.)
    const bool had_satellites = !e.satellites.empty();
    std::uint64_t removed = 0;
    for (auto& s : e.satellites)
      for (auto& sig : s.signals)
        if (!sig.empty() && !finite(sig)) {
          sig = gnss::SignalObservation{};
          ++removed;
        }
    if (removed > 0) {
      refused.add("gnss.non_finite_signal", removed);
      std::erase_if(e.satellites, [](const gnss::SatelliteObservation& s) {
        return std::all_of(s.signals.begin(), s.signals.end(),
                           [](const gnss::SignalObservation& sig) { return sig.empty(); });
      });
      if (had_satellites && e.satellites.empty()) return refused.add("gnss.empty_epoch");
    }
    ++accepted;
    if (have_heard) last_interval_ns = std::max<std::int64_t>(0, now_ns - last_heard_ns);
    have_heard = true;
    last_heard_ns = now_ns;
    if (use.publish) {
      have_published = true;
      last_published_ns = e.t_gps_ns;
    }
    if (use.solve) {
      have_solved = true;
      last_solved_ns = e.t_gps_ns;
      if (const auto fix = gnss::solve_spp(e, nav, config.spp))
        out.fixes.push_back(*fix);
      else
        ++spp_failed;
    }
    if (use.publish && use.solve) {
      out.raw.push_back(e);
      out.own.push_back(std::move(e));
    } else if (use.publish) {
      out.raw.push_back(std::move(e));
    } else {
      out.own.push_back(std::move(e));
    }
  }

  void ephemeris(const gnss::Ephemeris& e) {
    if (!nav.add(e)) return refused.add("gnss.unusable_ephemeris");
    out.ephemerides.push_back({EphemerisOut::Kind::decoded, services::ephemeris_key(e), "", e});
  }

  void ionosphere(const IonosphereItem& item) {
    nav.copy_ionosphere_utc(item.parameters);
    for (const gnss::IonosphereUtc& p : item.sets) {
      const auto it = iono_published.find(p.constellation);
      if (it != iono_published.end() && it->second == p) continue;
      iono_published[p.constellation] = p;
      out.ephemerides.push_back(
          {EphemerisOut::Kind::ionosphere_utc, services::ionosphere_utc_key(p.constellation), "", p});
    }
  }

  void update_phase(std::int64_t now_ns) {
    RawPublisherPhase p = RawPublisherPhase::waiting_for_receiver;
    const std::int64_t silence_ns = std::max(config.silence_timeout_ns, 3 * last_interval_ns);
    if (!connected || (have_heard && now_ns - last_heard_ns > silence_ns))
      p = RawPublisherPhase::receiver_silent;
    else if (have_heard)
      p = RawPublisherPhase::publishing;
    if (p != phase || phase_since_ns == 0) {
      phase = p;
      phase_since_ns = now_ns;
    }
  }

  gnss::NavigationData& nav;
  RawPublisherConfig config;
  std::vector<Item> queue;
  RawPublisherOutput out;
  ReasonCounts refused;
  gnss::DecoderCounters decoder;
  std::map<gnss::Constellation, gnss::IonosphereUtc> iono_published;
  bool have_published = false, have_solved = false, have_heard = false, connected = true, stepped = false;
  std::int64_t last_published_ns = 0, last_solved_ns = 0, last_heard_ns = 0, last_interval_ns = 0;
  std::int64_t last_step_ns = 0;
  std::uint64_t accepted = 0, spp_failed = 0;
  RawPublisherPhase phase = RawPublisherPhase::waiting_for_receiver;
  std::int64_t phase_since_ns = 0;
};

RawPublisherCore::RawPublisherCore(gnss::NavigationData& nav, RawPublisherConfig config)
    : impl_(std::make_unique<Impl>(nav, std::move(config))) {}
RawPublisherCore::~RawPublisherCore() = default;

void RawPublisherCore::add_epoch(const gnss::ObservationEpoch& e, EpochUse use) {
  impl_->queue.emplace_back(EpochItem{e, use});
}

void RawPublisherCore::add_ephemeris(const gnss::Ephemeris& e) {
  impl_->queue.emplace_back(EphemerisItem{e});
}

void RawPublisherCore::add_navigation(const gnss::NavigationData& known) {
  NavigationItem item;
  for (const auto& e : known.ephemerides()) item.known.add(e);
  item.known.copy_ionosphere_utc(known);
  impl_->queue.emplace_back(std::move(item));
}

void RawPublisherCore::publish_nearest(const gnss::NavigationData& known, gnss::GpsTimeNs t_ref,
                                       std::string source) {
  std::map<std::string, gnss::Ephemeris> nearest;
  for (const auto& e : known.ephemerides()) {
    const std::string key = services::ephemeris_key(e);
    const auto it = nearest.find(key);
    // RTKLIB refuses a Galileo record before its reference time, and the topic keeps one per key.
    const bool galileo = key.rfind('E', 0) == 0;
    auto better = [&](const gnss::Ephemeris& a, const gnss::Ephemeris& b) {
      const bool a_due = reference_ns(a) <= t_ref, b_due = reference_ns(b) <= t_ref;
      if (galileo && a_due != b_due) return a_due;
      return std::llabs(reference_ns(a) - t_ref) < std::llabs(reference_ns(b) - t_ref);
    };
    if (it == nearest.end() || better(e, it->second)) nearest.insert_or_assign(key, e);
  }
  NearestItem item;
  for (auto& [key, e] : nearest) item.latched.push_back({EphemerisOut::Kind::latched, key, source, e});
  impl_->queue.emplace_back(std::move(item));
}

void RawPublisherCore::add_ionosphere_utc(const gnss::NavigationData& own) {
  IonosphereItem item;
  item.parameters.copy_ionosphere_utc(own);
  item.sets = own.ionosphere_utc();
  impl_->queue.emplace_back(std::move(item));
}

void RawPublisherCore::set_receiver_connected(bool connected) { impl_->connected = connected; }
void RawPublisherCore::set_decoder_counters(const gnss::DecoderCounters& c) { impl_->decoder = c; }
void RawPublisherCore::refuse(std::string_view reason, std::uint64_t n) { impl_->refused.add(reason, n); }

RawPublisherOutput RawPublisherCore::step(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  // A run clock that went back: the receiver's silence is measured from the new time.
  if (s.stepped && now_gps_ns < s.last_step_ns) {
    s.refused.add("gnss.clock_backwards");
    s.last_heard_ns = std::min(s.last_heard_ns, now_gps_ns);
  }
  s.stepped = true;
  s.last_step_ns = now_gps_ns;
  std::vector<Item> queue;
  queue.swap(s.queue);
  for (Item& item : queue) {
    if (auto* e = std::get_if<EpochItem>(&item)) {
      s.epoch(*e, now_gps_ns);
    } else if (const auto* k = std::get_if<EphemerisItem>(&item)) {
      s.ephemeris(k->ephemeris);
    } else if (const auto* n = std::get_if<NavigationItem>(&item)) {
      for (const auto& e : n->known.ephemerides()) s.nav.add(e);
      s.nav.copy_ionosphere_utc(n->known);
    } else if (auto* l = std::get_if<NearestItem>(&item)) {
      for (auto& x : l->latched) s.out.ephemerides.push_back(std::move(x));
    } else {
      s.ionosphere(std::get<IonosphereItem>(item));
    }
  }
  s.update_phase(now_gps_ns);
  RawPublisherOutput out;
  std::swap(out, s.out);
  return out;
}

RawPublisherPhase RawPublisherCore::phase() const { return impl_->phase; }
std::int64_t RawPublisherCore::phase_since_gps_ns() const { return impl_->phase_since_ns; }

ReasonCounts RawPublisherCore::rejections() const {
  ReasonCounts r = impl_->refused;
  const gnss::DecoderCounters& d = impl_->decoder;
  r.add("gnss.decode_error", d.decode_errors);
  r.add("gnss.decoder_backwards_epoch", d.backwards_epochs);
  r.add("gnss.decoder_bad_signal", d.rejected_signals);
  r.add("gnss.decoder_empty_epoch", d.empty_epochs);
  r.add("gnss.decoder_refused_message", d.refused_messages);
  return r;
}

std::uint64_t RawPublisherCore::epochs_accepted() const { return impl_->accepted; }
std::uint64_t RawPublisherCore::spp_failed() const { return impl_->spp_failed; }
std::uint64_t RawPublisherCore::unusable_ephemerides() const {
  return impl_->refused.of("gnss.unusable_ephemeris");
}
const RawPublisherConfig& RawPublisherCore::config() const { return impl_->config; }

}  // namespace coopnav::gnss_service
