#include "coopnav/services/gnss/cdgnss_core.hpp"

#include <algorithm>
#include <set>
#include <variant>

namespace coopnav::gnss_service {

std::string_view to_string(CdgnssPhase p) {
  switch (p) {
    case CdgnssPhase::waiting_for_chief:
      return "waiting_for_chief";
    case CdgnssPhase::waiting_for_deputies:
      return "waiting_for_deputies";
    case CdgnssPhase::solving:
      return "solving";
  }
  return "unknown";
}

namespace {

// The engine's own drop counters of one slot, as reason ids.
void add_health(ReasonCounts& r, const gnss::DeputyHealth& h) {
  r.add("cdgnss.duplicate_epoch", h.duplicate_epochs);
  r.add("cdgnss.out_of_order", h.backwards_epochs);
  r.add("cdgnss.unmatched_epoch", h.unmatched_epochs);
  r.add("cdgnss.bad_signal", h.rejected_signals);
}

}  // namespace

struct CdgnssCore::Impl {
  struct Slot {
    gnss::DeputyId id = 0;
    std::uint64_t baselines = 0;
    std::int64_t last_heard_ns = 0;  // run clock
    std::int64_t last_epoch_ns = 0;  // data time of the last accepted epoch
  };
  struct ChiefItem {
    gnss::ObservationEpoch epoch;
  };
  struct DeputyItem {
    std::string vehicle;
    gnss::ObservationEpoch epoch;
  };

  Impl(gnss::NavigationData& n, CdgnssConfig c)
      : nav(n),
        config(std::move(c)),
        engine(nav, config.engine, [this](const gnss::CdgnssBaseline& b) { sink(b); }) {}

  void sink(const gnss::CdgnssBaseline& b) {
    const auto name = name_of.find(b.deputy);
    if (name == name_of.end()) return;
    if (b.status != gnss::FixStatus::fixed && b.status != gnss::FixStatus::float_ambiguities) {
      ++unusable;  // no carrier-phase solution: the estimator gets nothing for this epoch
      return;
    }
    ++slots[name->second].baselines;
    ++baselines;
    out.push_back({name->second, b});
  }

  void chief(const gnss::ObservationEpoch& e, std::int64_t now_ns) {
    if (have_chief && e.t_gps_ns == last_chief_epoch_ns) return refused.add("cdgnss.chief_duplicate_epoch");
    if (have_chief && e.t_gps_ns < last_chief_epoch_ns) return refused.add("cdgnss.chief_out_of_order");
    have_chief = true;
    last_chief_epoch_ns = e.t_gps_ns;
    last_chief_heard_ns = now_ns;
    engine.push_chief(e);
  }

  void deputy(const DeputyItem& item, std::int64_t now_ns) {
    if (item.vehicle == config.chief) return refused.add("cdgnss.chief_id_claimed");
    if (item.vehicle.empty()) return refused.add("cdgnss.no_vehicle");
    if (config.stale_after_ns > 0 && item.epoch.t_gps_ns < now_ns - config.stale_after_ns)
      return refused.add("cdgnss.stale_epoch");
    auto it = slots.find(item.vehicle);
    if (it != slots.end()) {
      const std::int64_t since_ns = item.epoch.t_gps_ns - it->second.last_epoch_ns;
      if (since_ns == 0) return refused.add("cdgnss.duplicate_epoch");
      if (since_ns < 0) return refused.add("cdgnss.out_of_order");
      if (since_ns < config.min_epoch_interval_ns) return refused.add("cdgnss.flood");
    } else {
      if (static_cast<int>(slots.size()) >= config.max_deputies) {
        refused.add("cdgnss.over_capacity");
        if (over_capacity_seen.insert(item.vehicle).second)
          events.push_back({DeputyEvent::Kind::over_capacity, item.vehicle, now_ns, 0, 0});
        return;
      }
      it = slots.emplace(item.vehicle, Slot{}).first;
      it->second.id = next_id++;
      name_of[it->second.id] = item.vehicle;
      engine.add_deputy(it->second.id);
      ++created;
      events.push_back({DeputyEvent::Kind::created, item.vehicle, now_ns, 0, 0});
    }
    it->second.last_heard_ns = now_ns;
    it->second.last_epoch_ns = item.epoch.t_gps_ns;
    engine.push_deputy(it->second.id, item.epoch);
  }

  void drop_silent(std::int64_t now_ns) {
    for (auto it = slots.begin(); it != slots.end();) {
      const std::int64_t silent_ns = now_ns - it->second.last_heard_ns;
      if (silent_ns <= config.engine_timeout_ns) {
        ++it;
        continue;
      }
      if (const gnss::DeputyHealth* h = engine.health(it->second.id)) add_health(retired, *h);
      events.push_back({DeputyEvent::Kind::dropped, it->first, now_ns, silent_ns, it->second.baselines});
      ++dropped;
      engine.remove_deputy(it->second.id);
      name_of.erase(it->second.id);
      it = slots.erase(it);
    }
  }

  void update_phase(std::int64_t now_ns) {
    CdgnssPhase p = CdgnssPhase::solving;
    if (!have_chief || now_ns - last_chief_heard_ns > config.engine_timeout_ns)
      p = CdgnssPhase::waiting_for_chief;
    else if (slots.empty())
      p = CdgnssPhase::waiting_for_deputies;
    if (p != phase || phase_since_ns == 0) {
      phase = p;
      phase_since_ns = now_ns;
    }
  }

  gnss::NavigationData& nav;
  CdgnssConfig config;
  gnss::CdgnssEngine engine;
  std::vector<std::variant<ChiefItem, DeputyItem>> queue;
  std::map<std::string, Slot> slots;
  std::map<gnss::DeputyId, std::string> name_of;
  std::set<std::string> over_capacity_seen;
  gnss::DeputyId next_id = 1;
  std::vector<NamedBaseline> out;
  std::vector<DeputyEvent> events;
  ReasonCounts refused, retired;
  bool have_chief = false, stepped = false;
  std::int64_t last_chief_epoch_ns = 0, last_chief_heard_ns = 0, last_step_ns = 0;
  std::uint64_t baselines = 0, unusable = 0, created = 0, dropped = 0, eph_merged = 0, iono_merged = 0;
  CdgnssPhase phase = CdgnssPhase::waiting_for_chief;
  std::int64_t phase_since_ns = 0;
};

CdgnssCore::CdgnssCore(gnss::NavigationData& nav, CdgnssConfig config)
    : impl_(std::make_unique<Impl>(nav, std::move(config))) {}
CdgnssCore::~CdgnssCore() = default;

void CdgnssCore::add_chief_epoch(const gnss::ObservationEpoch& e) {
  impl_->queue.emplace_back(Impl::ChiefItem{e});
}

void CdgnssCore::add_epoch(std::string_view vehicle, const gnss::ObservationEpoch& e) {
  impl_->queue.emplace_back(Impl::DeputyItem{std::string(vehicle), e});
}

bool CdgnssCore::add_ephemeris(const gnss::Ephemeris& e) {
  if (!impl_->nav.add(e)) return false;
  ++impl_->eph_merged;
  return true;
}

bool CdgnssCore::add_ionosphere_utc(gnss::IonosphereUtc p) {
  const auto held = impl_->nav.ionosphere_utc();
  const auto mine = std::find_if(held.begin(), held.end(), [&](const gnss::IonosphereUtc& h) {
    return h.constellation == p.constellation;
  });
  if (mine != held.end() && mine->has_ionosphere()) return false;
  if (mine != held.end() && mine->has_utc()) p.utc = mine->utc;  // the chief's own UTC stays
  if (!impl_->nav.set_ionosphere_utc(p)) return false;
  ++impl_->iono_merged;
  return true;
}

void CdgnssCore::refuse(std::string_view reason, std::uint64_t n) { impl_->refused.add(reason, n); }

std::vector<NamedBaseline> CdgnssCore::step(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  // A run clock that went back (a restarted clock source, a corrected system time): silences are
  // measured from here on, not from stamps of the abandoned future.
  if (s.stepped && now_gps_ns < s.last_step_ns) {
    s.refused.add("cdgnss.clock_backwards");
    for (auto& [name, slot] : s.slots) slot.last_heard_ns = std::min(slot.last_heard_ns, now_gps_ns);
    s.last_chief_heard_ns = std::min(s.last_chief_heard_ns, now_gps_ns);
  }
  s.stepped = true;
  s.last_step_ns = now_gps_ns;
  s.out.clear();
  std::vector<std::variant<Impl::ChiefItem, Impl::DeputyItem>> queue;
  queue.swap(s.queue);
  for (const auto& item : queue) {
    if (const auto* c = std::get_if<Impl::ChiefItem>(&item))
      s.chief(c->epoch, now_gps_ns);
    else
      s.deputy(std::get<Impl::DeputyItem>(item), now_gps_ns);
  }
  s.drop_silent(now_gps_ns);
  s.update_phase(now_gps_ns);
  std::vector<NamedBaseline> out;
  out.swap(s.out);
  return out;
}

std::vector<DeputyEvent> CdgnssCore::take_events() {
  std::vector<DeputyEvent> out;
  out.swap(impl_->events);
  return out;
}

CdgnssPhase CdgnssCore::phase() const { return impl_->phase; }
std::int64_t CdgnssCore::phase_since_gps_ns() const { return impl_->phase_since_ns; }

std::vector<std::string> CdgnssCore::deputies() const {
  std::vector<std::string> out;
  for (const auto& [name, slot] : impl_->slots) out.push_back(name);
  return out;
}

std::vector<DeputySummary> CdgnssCore::summaries() const {
  std::vector<DeputySummary> out;
  for (const auto& [name, slot] : impl_->slots)
    if (const gnss::DeputyHealth* h = impl_->engine.health(slot.id))
      out.push_back({name, *h, slot.baselines});
  return out;
}

ReasonCounts CdgnssCore::rejections() const {
  ReasonCounts r = impl_->refused;
  r.add(impl_->retired);
  for (const auto& [name, slot] : impl_->slots)
    if (const gnss::DeputyHealth* h = impl_->engine.health(slot.id)) add_health(r, *h);
  const gnss::ChiefHealth& c = impl_->engine.chief_health();
  r.add("cdgnss.chief_duplicate_epoch", c.duplicate_epochs);
  r.add("cdgnss.chief_out_of_order", c.backwards_epochs);
  r.add("cdgnss.chief_bad_signal", c.rejected_signals);
  return r;
}

std::uint64_t CdgnssCore::baselines() const { return impl_->baselines; }
std::uint64_t CdgnssCore::unusable_solutions() const { return impl_->unusable; }
std::uint64_t CdgnssCore::engines_created() const { return impl_->created; }
std::uint64_t CdgnssCore::engines_dropped() const { return impl_->dropped; }
std::uint64_t CdgnssCore::ephemerides_merged() const { return impl_->eph_merged; }
std::uint64_t CdgnssCore::ionosphere_sets_merged() const { return impl_->iono_merged; }
const CdgnssConfig& CdgnssCore::config() const { return impl_->config; }

}  // namespace coopnav::gnss_service
