#include "coopnav/services/monitor/station.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <tuple>
#include <utility>
#include <variant>

namespace coopnav::monitor_service {
namespace {

using json = nlohmann::json;
constexpr double kNs = 1e-9;

json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
json vec(const std::array<double, 3>& v) { return json::array({num(v[0]), num(v[1]), num(v[2])}); }
json vec(const std::optional<std::array<double, 3>>& v) { return v ? vec(*v) : json(nullptr); }
json counts(const std::vector<std::pair<std::string, std::uint64_t>>& c) {
  json j = json::object();
  for (const auto& [k, n] : c) j[k] = n;
  return j;
}

// The filter's innovation-gate rejections by source, from the estimator's reason ids
// ("estimator.<source>.<reason>" whose reason names the gate).
std::map<std::string, std::uint64_t> gate_counts(const ServiceView& estimator) {
  std::map<std::string, std::uint64_t> out;
  const std::string prefix = "estimator.";
  for (const auto& [id, n] : estimator.rejections) {
    if (id.rfind(prefix, 0) != 0 || id.find("gate") == std::string::npos) continue;
    const auto dot = id.find('.', prefix.size());
    if (dot == std::string::npos) continue;
    out[id.substr(prefix.size(), dot - prefix.size())] += n;
  }
  return out;
}

std::uint64_t total(const std::map<std::string, std::uint64_t>& m) {
  std::uint64_t n = 0;
  for (const auto& [k, v] : m) n += v;
  return n;
}

const ServiceView* find_service(const VehicleView& v, std::string_view name) {
  const auto it = v.services.find(name);
  return it == v.services.end() ? nullptr : &it->second;
}

bool aligning_phase(const std::string& phase) {
  return phase == "waiting_for_imu" || phase == "levelling" || phase == "aligning" || phase == "stalled";
}

}  // namespace

struct StationFeed::Impl {
  using Key = std::tuple<std::string, std::string, std::string>;  // kind, vehicle, subject
  StationConfig config;
  std::int64_t next_snapshot_ns = 0;
  std::map<std::string, std::int64_t, std::less<>> last_bias_ns;  // per vehicle, sample time
  std::deque<json> bias, events;                                  // for hello
  json snapshot = nullptr;
  std::map<Key, Alarm> alarms;
  std::set<std::string, std::less<>> navigated;  // vehicles whose estimator reached navigating
  std::map<std::string, std::deque<std::pair<std::int64_t, std::uint64_t>>, std::less<>> gate_history;

  template <class T>
  void keep(std::deque<json>& d, T&& j, std::size_t bound) {
    d.push_back(std::forward<T>(j));
    while (d.size() > bound) d.pop_front();
  }

  json event(const Report& r, const MonitorCore& core) const {
    return std::visit(
        [&](const auto& e) -> json {
          using T = std::decay_t<decltype(e)>;
          if constexpr (std::is_same_v<T, PeerReport>) {
            return {{"type", "event"},
                    {"kind", e.joined ? "join" : "leave"},
                    {"vehicle", e.vehicle},
                    {"topic", e.topic},
                    {"service", nullptr},
                    {"reason", e.joined ? json(nullptr) : json(to_string(e.reason))},
                    {"t_s", num(core.seconds_since_t0(e.t_gps_ns))}};
          } else if constexpr (std::is_same_v<T, ServiceReport>) {
            return {{"type", "event"},
                    {"kind", e.alive ? "join" : "leave"},
                    {"vehicle", e.vehicle},
                    {"topic", nullptr},
                    {"service", e.service},
                    {"reason", e.alive ? json(nullptr) : json(to_string(e.reason))},
                    {"t_s", num(core.seconds_since_t0(e.t_gps_ns))}};
          } else if constexpr (std::is_same_v<T, PhaseReport>) {
            return {{"type", "event"},      {"kind", "phase"},
                    {"vehicle", e.vehicle}, {"service", e.service},
                    {"phase", e.phase},     {"t_s", num(core.seconds_since_t0(e.t_gps_ns))}};
          } else {
            return nullptr;
          }
        },
        r);
  }

  std::optional<json> bias_point(const NavReport& n, const MonitorCore& core) {
    auto& last = last_bias_ns[n.vehicle];
    const auto interval_ns = static_cast<std::int64_t>(config.bias_interval_s * 1e9);
    if (last != 0 && n.t_gps_ns >= last && n.t_gps_ns - last < interval_ns) return std::nullopt;
    last = n.t_gps_ns;
    return json{{"type", "bias"},
                {"vehicle", n.vehicle},
                {"t_s", num(core.seconds_since_t0(n.t_gps_ns))},
                {"mode", to_string(n.mode)},
                {"acc_b_mps2", vec(n.acc_bias_b_mps2)},
                {"acc_sigma_b_mps2", vec(n.acc_bias_sigma_b_mps2)},
                {"acc_err_b_mps2", vec(n.acc_bias_err_b_mps2)},
                {"gyro_b_radps", vec(n.gyro_bias_b_radps)},
                {"gyro_sigma_b_radps", vec(n.gyro_bias_sigma_b_radps)},
                {"gyro_err_b_radps", vec(n.gyro_bias_err_b_radps)}};
  }

  // The alarms that hold now, from the view.
  std::map<Key, Alarm> judge(const MonitorCore& core, std::int64_t now_ns) {
    std::map<Key, Alarm> now;
    auto raise = [&](std::string kind, const std::string& vehicle, const std::string& subject,
                     std::string text) {
      Key k{kind, vehicle, subject};
      const auto old = alarms.find(k);
      now[k] = Alarm{std::move(kind), vehicle, subject, std::move(text),
                     old == alarms.end() ? now_ns : old->second.since_ns};
    };
    std::map<std::string, const BaselineView*> newest_baseline;  // per deputy, of any chief
    for (const auto& [chief, v] : core.vehicles())
      for (const auto& [deputy, b] : v.formation) {
        auto& slot = newest_baseline[deputy];
        if (slot == nullptr || b.received_ns > slot->received_ns) slot = &b;
        const double quiet_s = kNs * static_cast<double>(now_ns - b.received_ns);
        if (quiet_s <= config.deputy_lost_s && b.not_fixed_since_ns != 0 &&
            kNs * static_cast<double>(now_ns - b.not_fixed_since_ns) > config.cdgnss_float_alarm_s)
          raise("cdgnss_float", chief, deputy,
                "baseline to " + deputy + " " + std::string(to_string(b.last.status)) + " for over " +
                    std::to_string(static_cast<int>(config.cdgnss_float_alarm_s)) + " s");
      }
    for (const auto& [id, v] : core.vehicles()) {
      for (const auto& [name, s] : v.services)
        if (!s.alive && s.left_reason != LeaveReason::stopping)
          raise("service_down", id, name, name + " down (" + std::string(to_string(s.left_reason)) + ")");
      if (v.role == "deputy") {
        const auto b = newest_baseline.find(id);
        const bool stale = b != newest_baseline.end() &&
                           kNs * static_cast<double>(now_ns - b->second->received_ns) > config.deputy_lost_s;
        if (!v.online)
          raise("deputy_lost", id, "", id + " left the swarm");
        else if (stale)
          raise("deputy_lost", id, "",
                "no baseline to " + id + " for over " +
                    std::to_string(static_cast<int>(config.deputy_lost_s)) + " s");
      }
      const ServiceView* est = find_service(v, "estimator");
      if (est != nullptr && est->alive) {
        if (est->phase == "navigating") navigated.insert(id);
        if (navigated.count(id) && aligning_phase(est->phase))
          raise("filter_realigning", id, "estimator", "filter " + est->phase + " after navigating");
        auto& h = gate_history[id];
        const std::uint64_t gates = total(gate_counts(*est));
        h.emplace_back(now_ns, gates);
        const auto window_ns = static_cast<std::int64_t>(config.divergence_window_s * 1e9);
        while (h.size() > 1 && now_ns - h.front().first > window_ns) h.pop_front();
        const std::uint64_t in_window = gates - std::min(gates, h.front().second);
        if (in_window >= config.divergence_gate_rejections)
          raise("filter_diverging", id, "estimator",
                std::to_string(in_window) + " innovation-gate rejections in " +
                    std::to_string(static_cast<int>(config.divergence_window_s)) + " s");
      }
      if (v.last_nav && (v.last_nav->mode == NavMode::degraded || v.last_nav->mode == NavMode::failed))
        raise("filter_diverging", id, "nav", "nav/state mode " + std::string(to_string(v.last_nav->mode)));
    }
    return now;
  }

  json alarm_json(const Alarm& a, bool active, const MonitorCore& core, std::int64_t now_ns) const {
    return {{"type", "alarm"},
            {"kind", a.kind},
            {"vehicle", a.vehicle},
            {"subject", a.subject},
            {"active", active},
            {"text", a.text},
            {"since_s", num(core.seconds_since_t0(a.since_ns))},
            {"t_s", num(core.seconds_since_t0(now_ns))}};
  }

  json vehicle_json(const std::string& id, const VehicleView& v, const MonitorCore& core,
                    std::int64_t now_ns) const {
    json services = json::array();
    for (const auto& [name, s] : v.services) {
      services.push_back({{"name", name},
                          {"alive", s.alive},
                          {"state", to_string(s.state)},
                          {"phase", s.phase},
                          {"reason", s.alive ? json(nullptr) : json(to_string(s.left_reason))}});
    }
    // This vehicle as a deputy: its newest baseline at a chief, and the chief's detections of it.
    json cdgnss = nullptr;
    std::uint64_t detections = 0;
    for (const auto& [chief, c] : core.vehicles()) {
      if (const auto b = c.formation.find(id); b != c.formation.end()) {
        cdgnss = {{"chief", chief},
                  {"status", to_string(b->second.last.status)},
                  {"fix_ratio", num(b->second.fix_ratio())},
                  {"engine_fix_ratio", num(b->second.last.fix_ratio)},
                  {"age_s", num(b->second.last.age_of_differential_s)},
                  {"since_s", num(kNs * static_cast<double>(now_ns - b->second.received_ns))},
                  {"baselines", b->second.count}};
      }
      if (const auto l = c.los_per_deputy.find(id); l != c.los_per_deputy.end()) detections += l->second;
    }
    json vision = nullptr;
    if (const ServiceView* s = find_service(v, "vision"); s != nullptr || v.los > 0) {
      std::uint64_t rejected = 0;
      if (s != nullptr)
        for (const auto& [reason, n] : s->rejections) rejected += n;
      vision = {{"detections", v.los},
                {"by_deputy", json(v.los_per_deputy)},
                {"rejections", rejected},
                {"by_reason", s != nullptr ? counts(s->rejections) : json::object()}};
    }
    json filter = nullptr;
    if (const ServiceView* e = find_service(v, "estimator"); e != nullptr || v.last_nav) {
      const auto gates = e != nullptr ? gate_counts(*e) : std::map<std::string, std::uint64_t>{};
      filter = {{"phase", e != nullptr ? json(e->phase) : json(nullptr)},
                {"mode", v.last_nav ? json(to_string(v.last_nav->mode)) : json(nullptr)},
                {"gate_rejections", total(gates)},
                {"gate_by_source", json(gates)},
                {"deputies_used", v.deputies_used},
                {"nav_states", v.nav_states}};
    }
    return {{"id", id},
            {"role", v.role},
            {"online", v.online},
            {"heard_s", v.last_heard_ns > 0 ? num(core.seconds_since_t0(v.last_heard_ns)) : json(nullptr)},
            {"fix", v.fix ? json(to_string(*v.fix)) : json(nullptr)},
            {"services", services},
            {"cdgnss", cdgnss},
            {"detections", detections},
            {"vision", vision},
            {"filter", filter}};
  }

  json snapshot_json(const MonitorCore& core, std::int64_t now_ns) const {
    json vehicles = json::array(), formations = json::array(), active = json::array();
    for (const auto& [id, v] : core.vehicles()) {
      vehicles.push_back(vehicle_json(id, v, core, now_ns));
      if (v.formation.empty()) continue;
      json deputies = json::array();
      for (const auto& [d, b] : v.formation) {
        deputies.push_back({{"id", d},
                            {"r_sd_ned_m", vec(b.last.r_sd_ned_m)},
                            {"sigma_ned_m", vec(b.last.sigma_ned_m)},
                            {"status", to_string(b.last.status)},
                            {"since_s", num(kNs * static_cast<double>(now_ns - b.received_ns))}});
      }
      formations.push_back({{"chief", id}, {"deputies", deputies}});
    }
    for (const auto& [k, a] : alarms) active.push_back(alarm_json(a, true, core, now_ns));
    return {{"type", "snapshot"},
            {"t_s", num(core.seconds_since_t0(now_ns))},
            {"scored", core.config().score_against_truth},
            {"vehicles", vehicles},
            {"formations", formations},
            {"alarms", active}};
  }
};

StationFeed::StationFeed(StationConfig config) : impl_(std::make_unique<Impl>()) { impl_->config = config; }
StationFeed::~StationFeed() = default;
StationFeed::StationFeed(StationFeed&&) noexcept = default;
StationFeed& StationFeed::operator=(StationFeed&&) noexcept = default;
const StationConfig& StationFeed::config() const { return impl_->config; }

std::vector<std::string> StationFeed::update(const std::vector<Report>& reports, const MonitorCore& core,
                                             std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  std::vector<std::string> out;
  for (const Report& r : reports) {
    if (const auto* n = std::get_if<NavReport>(&r)) {
      if (auto p = s.bias_point(*n, core)) {
        out.push_back(p->dump());
        s.keep(s.bias, std::move(*p), s.config.history_points);
      }
      continue;
    }
    json e = s.event(r, core);
    out.push_back(e.dump());
    s.keep(s.events, std::move(e), s.config.history_events);
  }
  std::map<Impl::Key, Alarm> now = s.judge(core, now_gps_ns);
  for (const auto& [k, a] : now) {
    if (s.alarms.count(k)) continue;
    json j = s.alarm_json(a, true, core, now_gps_ns);
    out.push_back(j.dump());
    s.keep(s.events, std::move(j), s.config.history_events);
  }
  for (const auto& [k, a] : s.alarms) {
    if (now.count(k)) continue;
    json j = s.alarm_json(a, false, core, now_gps_ns);
    out.push_back(j.dump());
    s.keep(s.events, std::move(j), s.config.history_events);
  }
  s.alarms = std::move(now);
  if (now_gps_ns >= s.next_snapshot_ns) {
    // On a steady cadence (not from the poll that was late), unless it fell a whole interval behind.
    const auto interval_ns = static_cast<std::int64_t>(s.config.snapshot_interval_s * 1e9);
    s.next_snapshot_ns = s.next_snapshot_ns == 0 || now_gps_ns - s.next_snapshot_ns > interval_ns
                             ? now_gps_ns + interval_ns
                             : s.next_snapshot_ns + interval_ns;
    s.snapshot = s.snapshot_json(core, now_gps_ns);
    out.push_back(s.snapshot.dump());
  }
  return out;
}

std::string StationFeed::hello() const {
  const Impl& s = *impl_;
  json bias = json::array(), events = json::array();
  for (const json& b : s.bias) bias.push_back(b);
  for (const json& e : s.events) events.push_back(e);
  return json{{"type", "hello"},
              {"protocol", "coopnav.station.v1"},
              {"snapshot", s.snapshot},
              {"bias", bias},
              {"events", events}}
      .dump();
}

std::vector<Alarm> StationFeed::active_alarms() const {
  std::vector<Alarm> out;
  for (const auto& [k, a] : impl_->alarms) out.push_back(a);
  return out;
}

}  // namespace coopnav::monitor_service
