#include "coopnav/services/monitor/core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <utility>

#include "coopnav/core/units.hpp"

namespace coopnav::monitor_service {
namespace {

using core::kDeg_rad;
constexpr std::int64_t kSecond_ns = 1'000'000'000;
// Entries of a nav/state's fused/not_fused lists and of a status's rejections kept at most.
constexpr std::size_t kMaxListEntries = 256;

bool finite(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
}

}  // namespace

std::string_view to_string(Stream s) {
  switch (s) {
    case Stream::fix:
      return "gnss/fix";
    case Stream::baseline:
      return "cdgnss/baseline";
    case Stream::los:
      return "vision/los";
    case Stream::nav:
      return "nav/state";
    case Stream::truth:
      return "sim/truth";
    case Stream::status:
      return "vehicle/status";
  }
  return "?";
}

std::string_view owner_of(Stream s) {
  switch (s) {
    case Stream::fix:
    case Stream::baseline:
      return "gnss";
    case Stream::los:
      return "vision";
    case Stream::nav:
      return "estimator";
    case Stream::truth:
      return "sensors";
    case Stream::status:
      return "";
  }
  return "";
}

std::string_view to_string(FixStatus s) {
  switch (s) {
    case FixStatus::none:
      return "none";
    case FixStatus::single:
      return "single";
    case FixStatus::dgps:
      return "dgps";
    case FixStatus::float_solution:
      return "float";
    case FixStatus::fixed:
      return "fixed";
  }
  return "none";
}

std::string_view to_string(ServiceState s) {
  switch (s) {
    case ServiceState::unspecified:
      return "unspecified";
    case ServiceState::starting:
      return "starting";
    case ServiceState::running:
      return "running";
    case ServiceState::degraded:
      return "degraded";
    case ServiceState::stopping:
      return "stopping";
  }
  return "unspecified";
}

std::string_view to_string(LeaveReason r) {
  switch (r) {
    case LeaveReason::none:
      return "none";
    case LeaveReason::writer_gone:
      return "writer_gone";
    case LeaveReason::liveliness_lost:
      return "liveliness_lost";
    case LeaveReason::data_timeout:
      return "data_timeout";
    case LeaveReason::status_timeout:
      return "status_timeout";
    case LeaveReason::stopping:
      return "stopping";
  }
  return "none";
}

MonitorCore::MonitorCore(CoreConfig config) : config_(std::move(config)), t0_ns_(config_.t0_gps_ns) {}

void MonitorCore::start(std::int64_t now_gps_ns) {
  if (t0_ns_ == 0) t0_ns_ = now_gps_ns;
}

double MonitorCore::seconds_since_t0(std::int64_t t_gps_ns) const {
  // A time from a message (vehicle/status's phase_since) may be anything: no signed overflow.
  std::int64_t dt_ns = 0;
  if (__builtin_sub_overflow(t_gps_ns, t0_ns_, &dt_ns))
    return (static_cast<double>(t_gps_ns) - static_cast<double>(t0_ns_)) * 1e-9;
  return static_cast<double>(dt_ns) * 1e-9;
}

bool MonitorCore::valid_name(std::string_view name) const {
  if (name.size() > config_.max_name_length) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x20 && u != 0x7f;
  });
}

void MonitorCore::refuse(VehicleView* v, std::string_view reason) {
  if (v != nullptr)
    v->rejected.add(reason);
  else
    unattributed_.add(reason);
}

ReasonCounts MonitorCore::rejections() const {
  ReasonCounts all = unattributed_;
  for (const auto& [id, v] : vehicles_)
    for (const auto& [reason, n] : v.rejected.all()) all.add(reason, n);
  return all;
}

MonitorCore::Admitted MonitorCore::admit(const SampleInfo& s, Stream stream) {
  if (s.vehicle.empty() || !valid_name(s.vehicle)) {
    refuse(nullptr, "monitor.bad_name");
    return {};
  }
  auto it = vehicles_.find(s.vehicle);
  if (it == vehicles_.end()) {
    if (vehicles_.size() >= config_.max_vehicles) {
      refuse(nullptr, "monitor.too_many_vehicles");
      return {};
    }
    it = vehicles_.emplace(std::string(s.vehicle), VehicleView{}).first;
  }
  VehicleView& v = it->second;
  if (!valid_name(s.subject)) {
    refuse(&v, "monitor.bad_name");
    return {};
  }
  Tracking& t = tracking_[it->first];
  // A flood is refused first: cheap, and nothing of it reaches the view.
  Rate& r = t.rate[stream];
  if (s.received_ns - r.window_start_ns >= kSecond_ns || s.received_ns < r.window_start_ns) {
    r.window_start_ns = s.received_ns;
    r.count = 0;
  }
  if (++r.count > config_.max_samples_per_s) {
    refuse(&v, "monitor.flood");
    return {};
  }
  const std::int64_t age_ns = s.received_ns - s.stamp_ns;
  // A latched status may be old when it reaches a monitor that starts late: not judged by age.
  if (stream != Stream::status && config_.stale_after_ns > 0 && age_ns > config_.stale_after_ns) {
    refuse(&v, "monitor.stale");
    return {};
  }
  const std::pair<Stream, std::string> key(stream, std::string(s.subject));
  auto o = t.order.find(key);
  if (o == t.order.end()) {
    if (t.order.size() >= 4 * config_.max_deputies + config_.max_services_per_vehicle) {
      refuse(&v, "monitor.too_many_subjects");
      return {};
    }
    o = t.order.emplace(key, Order{}).first;
  } else if (s.seq == o->second.seq && s.stamp_ns == o->second.stamp_ns) {
    refuse(&v, "monitor.duplicate");
    return {};
  } else if (s.stamp_ns < o->second.stamp_ns) {
    refuse(&v, "monitor.out_of_order");
    return {};
  }
  o->second = Order{s.seq, s.stamp_ns};
  const bool late = stream != Stream::status && config_.late_after_ns > 0 && age_ns > config_.late_after_ns;
  if (late) ++v.late;
  if (stream != Stream::truth) v.last_heard_ns = std::max(v.last_heard_ns, s.stamp_ns);
  return {&v, &it->first, late};
}

ServiceView* MonitorCore::service(VehicleView& v, std::string_view name) {
  auto it = v.services.find(name);
  if (it != v.services.end()) return &it->second;
  if (v.services.size() >= config_.max_services_per_vehicle) {
    refuse(&v, "monitor.too_many_services");
    return nullptr;
  }
  return &v.services.emplace(std::string(name), ServiceView{}).first->second;
}

void MonitorCore::evidence(VehicleView& v, const std::string& vehicle, std::string_view name,
                           std::optional<Stream> stream, std::int64_t t_ns) {
  ServiceView* sv = service(v, name);
  if (sv == nullptr) return;
  if (stream)
    sv->live_streams.insert(*stream);
  else {
    sv->status_live = true;
    sv->last_status_ns = t_ns;
  }
  if (sv->alive) return;
  sv->alive = true;
  sv->left_reason = LeaveReason::none;
  sv->changed_ns = t_ns;
  reports_.push_back(ServiceReport{vehicle, std::string(name), true, LeaveReason::none, t_ns});
}

void MonitorCore::settle(const std::string& vehicle, const std::string& name, ServiceView& sv,
                         LeaveReason reason, std::int64_t t_ns) {
  if (!sv.alive || sv.status_live || !sv.live_streams.empty()) return;
  sv.alive = false;
  sv.left_reason = reason;
  sv.changed_ns = t_ns;
  reports_.push_back(ServiceReport{vehicle, name, false, reason, t_ns});
}

bool MonitorCore::add_fix(const SampleInfo& s, const FixInput& f) {
  const Admitted a = admit(s, Stream::fix);
  if (a.view == nullptr) return false;
  a.view->fix = f.status;
  ++a.view->fixes;
  evidence(*a.view, *a.id, owner_of(Stream::fix), Stream::fix, s.received_ns);
  return true;
}

bool MonitorCore::add_baseline(const SampleInfo& s, std::string_view deputy) {
  const Admitted a = admit(s, Stream::baseline);
  if (a.view == nullptr) return false;
  VehicleView& v = *a.view;
  if (deputy.empty() || !valid_name(deputy)) {
    refuse(&v, "monitor.bad_name");
    return false;
  }
  auto it = v.baselines.find(deputy);
  if (it == v.baselines.end()) {
    if (v.baselines.size() >= config_.max_deputies) {
      refuse(&v, "monitor.too_many_deputies");
      return false;
    }
    it = v.baselines.emplace(std::string(deputy), 0).first;
  }
  ++it->second;
  v.role = "chief";
  evidence(v, *a.id, owner_of(Stream::baseline), Stream::baseline, s.received_ns);
  return true;
}

bool MonitorCore::add_los(const SampleInfo& s, std::string_view deputy) {
  const Admitted a = admit(s, Stream::los);
  if (a.view == nullptr) return false;
  if (!valid_name(deputy)) {
    refuse(a.view, "monitor.bad_name");
    return false;
  }
  ++a.view->los;
  evidence(*a.view, *a.id, owner_of(Stream::los), Stream::los, s.received_ns);
  return true;
}

bool MonitorCore::add_truth(const SampleInfo& s, const TruthInput& t) {
  const Admitted a = admit(s, Stream::truth);
  if (a.view == nullptr) return false;
  if (!std::isfinite(t.heading_rad) || !finite(t.accel_bias_b_mps2) || !finite(t.gyro_bias_b_radps)) {
    refuse(a.view, "monitor.non_finite");
    return false;
  }
  a.view->truth = t;
  evidence(*a.view, *a.id, owner_of(Stream::truth), Stream::truth, s.received_ns);
  return true;
}

bool MonitorCore::add_nav(const SampleInfo& s, const NavInput& n) {
  const Admitted a = admit(s, Stream::nav);
  if (a.view == nullptr) return false;
  VehicleView& v = *a.view;
  const bool numbers_finite = std::isfinite(n.heading_rad) && finite(n.accel_bias_b_mps2) &&
                              finite(n.gyro_bias_b_radps) &&
                              std::all_of(n.error_variances.begin(), n.error_variances.end(),
                                          [](double x) { return std::isfinite(x); });
  if (!numbers_finite) {
    refuse(&v, "monitor.non_finite");
    return false;
  }
  if (n.deputies_used.size() > config_.max_deputies ||
      n.fused.size() + n.not_fused.size() > kMaxListEntries) {
    refuse(&v, "monitor.oversized");
    return false;
  }
  auto names_ok = [&](const auto& list) {
    return std::all_of(list.begin(), list.end(), [&](const auto& e) { return valid_name(e.first); });
  };
  if (!std::all_of(n.deputies_used.begin(), n.deputies_used.end(),
                   [&](const std::string& d) { return valid_name(d); }) ||
      !names_ok(n.fused) || !names_ok(n.not_fused)) {
    refuse(&v, "monitor.bad_name");
    return false;
  }
  NavReport r;
  r.vehicle = *a.id;
  r.t_gps_ns = n.t_gps_ns;
  r.deputies_used = n.deputies_used;
  const auto& d = n.error_variances;
  auto sd = [&](std::size_t i) { return std::sqrt(std::max(0.0, d[i])); };
  if (d.size() >= 15) {
    r.att_sigma_deg = std::array<double, 3>{sd(6) / kDeg_rad, sd(7) / kDeg_rad, sd(8) / kDeg_rad};
    r.acc_bias_sigma_mps2 = std::max({sd(9), sd(10), sd(11)});
    r.gyro_bias_sigma_radps = std::max({sd(12), sd(13), sd(14)});
  }
  if (config_.score_against_truth) {
    // The last errors stay until the next nav/state that pairs with truth.
    if (v.last_nav) {
      r.heading_err_deg = v.last_nav->heading_err_deg;
      r.acc_bias_err_mps2 = v.last_nav->acc_bias_err_mps2;
      r.gyro_bias_err_radps = v.last_nav->gyro_bias_err_radps;
    }
    if (v.truth && std::llabs(v.truth->t_gps_ns - n.t_gps_ns) < config_.truth_pairing_ns) {
      r.heading_err_deg = core::wrap_pi(n.heading_rad - v.truth->heading_rad) / kDeg_rad;
      r.acc_bias_err_mps2 = distance(n.accel_bias_b_mps2, v.truth->accel_bias_b_mps2);
      r.gyro_bias_err_radps = distance(n.gyro_bias_b_radps, v.truth->gyro_bias_b_radps);
    }
  }
  r.imu_samples = n.imu_samples;
  r.fused = n.fused;
  r.not_fused = n.not_fused;
  r.late = a.late;
  v.role = "chief";
  ++v.nav_states;
  ++nav_states_;
  v.deputies_used = n.deputies_used;
  v.last_nav = r;
  evidence(v, *a.id, owner_of(Stream::nav), Stream::nav, s.received_ns);
  reports_.push_back(std::move(r));
  return true;
}

bool MonitorCore::add_status(const SampleInfo& s, const StatusInput& st) {
  const Admitted a = admit(s, Stream::status);
  if (a.view == nullptr) return false;
  VehicleView& v = *a.view;
  const std::string_view name = s.subject.empty() ? std::string_view(st.service) : s.subject;
  if (name.empty() || !valid_name(name) || !valid_name(st.phase)) {
    refuse(&v, "monitor.bad_name");
    return false;
  }
  if (st.rejections.size() > kMaxListEntries) {
    refuse(&v, "monitor.oversized");
    return false;
  }
  if (!std::all_of(st.rejections.begin(), st.rejections.end(),
                   [&](const auto& e) { return valid_name(e.first); })) {
    refuse(&v, "monitor.bad_name");
    return false;
  }
  if (st.role == Role::chief) v.role = "chief";
  if (st.role == Role::ground) v.role = "ground";
  if (st.state == ServiceState::stopping) {
    ServiceView* sv = service(v, name);
    if (sv == nullptr) return false;
    sv->state = st.state;
    sv->rejections = st.rejections;
    sv->status_live = false;
    sv->last_status_ns = s.received_ns;
    settle(*a.id, std::string(name), *sv, LeaveReason::stopping, s.received_ns);
    return true;
  }
  evidence(v, *a.id, name, std::nullopt, s.received_ns);
  auto it = v.services.find(name);
  if (it == v.services.end()) return false;  // beyond the bound: counted by evidence()
  ServiceView& sv = it->second;
  if (!st.phase.empty() && st.phase != sv.phase)
    reports_.push_back(PhaseReport{*a.id, std::string(name), st.phase, st.phase_since_gps_ns, s.received_ns});
  sv.state = st.state;
  sv.phase = st.phase;
  sv.phase_since_gps_ns = st.phase_since_gps_ns;
  sv.rejections = st.rejections;
  sv.heartbeat_period_ns = st.heartbeat_period_ns;
  return true;
}

void MonitorCore::add_peer(const PeerInput& p) {
  if (p.vehicle.empty() || !valid_name(p.vehicle)) return refuse(nullptr, "monitor.bad_name");
  auto it = vehicles_.find(p.vehicle);
  if (it == vehicles_.end()) {
    if (!p.joined) return;  // never heard: nothing to end
    if (vehicles_.size() >= config_.max_vehicles) return refuse(nullptr, "monitor.too_many_vehicles");
    it = vehicles_.emplace(p.vehicle, VehicleView{}).first;
  }
  VehicleView& v = it->second;
  if (p.stream == Stream::fix || p.stream == Stream::nav) {
    v.online = p.joined;
    if (p.joined)
      ++joins_;
    else
      ++leaves_;
    reports_.push_back(PeerReport{p.vehicle, p.topic, p.joined, p.reason, p.t_gps_ns});
  }
  if (p.joined) return;  // a service is heard from its samples
  const bool process_gone = p.reason == LeaveReason::writer_gone || p.reason == LeaveReason::liveliness_lost;
  // A writer that comes back may start its stamps and sequence numbers anew.
  auto t = tracking_.find(p.vehicle);
  if (t != tracking_.end() && process_gone) {
    for (auto o = t->second.order.begin(); o != t->second.order.end();)
      o = o->first.first == p.stream ? t->second.order.erase(o) : std::next(o);
  }
  if (p.stream == Stream::status) {
    // The vehicle's last status writer went: no service of it has a live status.
    for (auto& [name, sv] : v.services) {
      sv.status_live = false;
      settle(it->first, name, sv, p.reason, p.t_gps_ns);
    }
    return;
  }
  const auto s = v.services.find(owner_of(p.stream));
  if (s == v.services.end()) return;
  ServiceView& sv = s->second;
  if (process_gone) {  // the writer's process is gone, and with it the service
    sv.status_live = false;
    sv.live_streams.clear();
  } else {
    sv.live_streams.erase(p.stream);
  }
  settle(it->first, s->first, sv, p.reason, p.t_gps_ns);
}

std::vector<Report> MonitorCore::step(std::int64_t now_gps_ns) {
  if (t0_ns_ == 0) t0_ns_ = now_gps_ns;
  if (config_.status_timeout_ns > 0 || config_.min_heartbeat_timeout_ns > 0) {
    for (auto& [id, v] : vehicles_) {
      for (auto& [name, sv] : v.services) {
        const std::int64_t timeout_ns =
            sv.heartbeat_period_ns > 0
                ? std::max(static_cast<std::int64_t>(config_.heartbeat_periods *
                                                     static_cast<double>(sv.heartbeat_period_ns)),
                           config_.min_heartbeat_timeout_ns)
                : config_.status_timeout_ns;
        if (!sv.status_live || timeout_ns <= 0 || now_gps_ns - sv.last_status_ns <= timeout_ns) continue;
        sv.status_live = false;
        settle(id, name, sv, LeaveReason::status_timeout, now_gps_ns);
      }
    }
  }
  return std::exchange(reports_, {});
}

}  // namespace coopnav::monitor_service
