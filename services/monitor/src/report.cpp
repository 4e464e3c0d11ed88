#include "coopnav/services/monitor/report.hpp"

#include <cstdio>
#include <type_traits>

#include "coopnav/services/json_line.hpp"

namespace coopnav::monitor_service {
namespace {

using services::json_quote;
using services::JsonLine;
using ull = unsigned long long;

template <class List>
std::string json_counts(const List& counts) {
  std::string out = "{";
  for (const auto& [k, n] : counts) {
    if (out.size() > 1) out += ',';
    out += json_quote(k) + ":" + std::to_string(n);
  }
  return out + "}";
}

std::string json_strings(const std::vector<std::string>& v) {
  std::string out = "[";
  for (const std::string& s : v) {
    if (out.size() > 1) out += ',';
    out += json_quote(s);
  }
  return out + "]";
}

std::string change_of(bool joined) { return joined ? "joined" : "left"; }

std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string json_nav(const NavReport& n, const MonitorCore& core) {
  JsonLine j;
  j.add("event", "nav").add("vehicle", n.vehicle).add_fixed("t_s", core.seconds_since_t0(n.t_gps_ns), 3);
  j.add_raw("deputies_used", json_strings(n.deputies_used))
      .add("n_deputies", static_cast<std::uint64_t>(n.deputies_used.size()));
  if (n.att_sigma_deg) {
    const auto& a = *n.att_sigma_deg;
    j.add_raw("att_sigma_deg", "[" + services::json_fixed(a[0], 4) + "," + services::json_fixed(a[1], 4) +
                                   "," + services::json_fixed(a[2], 4) + "]");
  } else {
    j.add_null("att_sigma_deg");
  }
  n.acc_bias_sigma_mps2 ? j.add_sci("acc_bias_sigma_mps2", *n.acc_bias_sigma_mps2, 3)
                        : j.add_null("acc_bias_sigma_mps2");
  n.gyro_bias_sigma_radps ? j.add_sci("gyro_bias_sigma_radps", *n.gyro_bias_sigma_radps, 3)
                          : j.add_null("gyro_bias_sigma_radps");
  // Errors against truth only when there are some (a simulation, paired with sim/truth).
  if (n.heading_err_deg) j.add_fixed("heading_err_deg", *n.heading_err_deg, 4);
  if (n.acc_bias_err_mps2) j.add_sci("acc_bias_err_mps2", *n.acc_bias_err_mps2, 4);
  if (n.gyro_bias_err_radps) j.add_sci("gyro_bias_err_radps", *n.gyro_bias_err_radps, 4);
  j.add("imu_samples", n.imu_samples)
      .add_raw("fused", json_counts(n.fused))
      .add_raw("not_fused", json_counts(n.not_fused));
  j.add("t_gps_ns", n.t_gps_ns).add("late", n.late);
  return j.str();
}

std::string json_of(const Report& r, const MonitorCore& core) {
  return std::visit(
      [&](const auto& e) -> std::string {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, NavReport>) {
          return json_nav(e, core);
        } else if constexpr (std::is_same_v<T, PeerReport>) {
          return JsonLine()
              .add("event", "peer")
              .add("vehicle", e.vehicle)
              .add("topic", e.topic)
              .add("change", change_of(e.joined))
              .add("reason", to_string(e.reason))
              .add_fixed("t_s", core.seconds_since_t0(e.t_gps_ns), 3)
              .str();
        } else if constexpr (std::is_same_v<T, ServiceReport>) {
          return JsonLine()
              .add("event", "service")
              .add("vehicle", e.vehicle)
              .add("service", e.service)
              .add("change", change_of(e.alive))
              .add("reason", to_string(e.reason))
              .add_fixed("t_s", core.seconds_since_t0(e.t_gps_ns), 3)
              .str();
        } else {
          return JsonLine()
              .add("event", "phase")
              .add("vehicle", e.vehicle)
              .add("service", e.service)
              .add("phase", e.phase)
              .add_fixed("phase_since_s", core.seconds_since_t0(e.phase_since_gps_ns), 3)
              .add_fixed("t_s", core.seconds_since_t0(e.t_gps_ns), 3)
              .str();
        }
      },
      r);
}

std::string line(const char* fmt, double t_s, const std::string& vehicle, const std::string& rest) {
  char head[64];
  std::snprintf(head, sizeof head, fmt, t_s);
  std::string name = vehicle;
  if (name.size() < 10) name.resize(10, ' ');
  return head + name + " " + rest;
}

}  // namespace

std::string json_line(const Report& r, const MonitorCore& core) { return json_of(r, core); }

std::string text_line(const Report& r, const MonitorCore& core) {
  return std::visit(
      [&](const auto& e) -> std::string {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, NavReport>) {
          return "";
        } else if constexpr (std::is_same_v<T, PeerReport>) {
          return line("monitor: %8.1f s  ", core.seconds_since_t0(e.t_gps_ns), e.vehicle,
                      change_of(e.joined) + " " + e.topic + " (" + std::string(to_string(e.reason)) + ")");
        } else if constexpr (std::is_same_v<T, ServiceReport>) {
          return line("monitor: %8.1f s  ", core.seconds_since_t0(e.t_gps_ns), e.vehicle,
                      "service " + e.service +
                          (e.alive ? " alive" : " left (" + std::string(to_string(e.reason)) + ")"));
        } else {
          return line("monitor: %8.1f s  ", core.seconds_since_t0(e.t_gps_ns), e.vehicle,
                      "service " + e.service + " phase " + e.phase);
        }
      },
      r);
}

std::vector<std::string> interval_json_lines(const MonitorCore& core, std::int64_t now_gps_ns) {
  std::vector<std::string> out;
  const double now_s = core.seconds_since_t0(now_gps_ns);
  for (const auto& [id, v] : core.vehicles()) {
    std::uint64_t baselines = 0;
    for (const auto& [d, n] : v.baselines) baselines += n;
    out.push_back(JsonLine()
                      .add("event", "traffic")
                      .add("vehicle", id)
                      .add_fixed("t_s", now_s, 3)
                      .add("fixes", v.fixes)
                      .add("baselines", baselines)
                      .add("los", v.los)
                      .add("nav_states", v.nav_states)
                      .add("late", v.late)
                      .add("online", v.online)
                      .add_raw("rejected", json_counts(v.rejected.all()))
                      .str());
  }
  for (const auto& [id, v] : core.vehicles()) {
    for (const auto& [name, s] : v.services) {
      JsonLine j;
      j.add("event", "health")
          .add("vehicle", id)
          .add("service", name)
          .add_fixed("t_s", now_s, 3)
          .add("alive", s.alive);
      if (!s.alive) j.add("reason", to_string(s.left_reason));
      std::vector<std::string> evidence;
      if (s.status_live) evidence.emplace_back(to_string(Stream::status));
      for (const Stream st : s.live_streams) evidence.emplace_back(to_string(st));
      j.add_raw("evidence", json_strings(evidence));
      if (s.heartbeat_period_ns > 0)
        j.add_fixed("heartbeat_s", 1e-9 * static_cast<double>(s.heartbeat_period_ns), 3);
      if (s.last_status_ns > 0) {
        j.add("state", to_string(s.state)).add("phase", s.phase);
        s.phase_since_gps_ns > 0
            ? j.add_fixed("in_phase_s", 1e-9 * static_cast<double>(now_gps_ns - s.phase_since_gps_ns), 3)
            : j.add_null("in_phase_s");
        j.add_raw("rejections", json_counts(s.rejections));
      }
      out.push_back(j.str());
    }
  }
  return out;
}

std::string table(const MonitorCore& core, std::int64_t now_gps_ns) {
  std::string out;
  char buf[1024];
  std::snprintf(buf, sizeof buf, "\n-- t = %7.1f s -- %zu vehicles --\n", core.seconds_since_t0(now_gps_ns),
                core.vehicles().size());
  out += buf;
  std::snprintf(buf, sizeof buf, "%-10s %-6s %-7s %8s %-6s %-22s %-18s %-21s %9s %9s %9s %s\n", "vehicle",
                "role", "state", "heard_s", "fix", "baselines", "deputies_in_filter", "att_sigma_deg(n,e,d)",
                "hdg_err", "acc_err", "gyro_err", "refused");
  out += buf;
  for (const auto& [id, v] : core.vehicles()) {
    std::string bl, used, refused;
    for (const auto& [d, n] : v.baselines) bl += d + ":" + std::to_string(n) + " ";
    for (const auto& u : v.deputies_used) used += u + " ";
    for (const auto& [reason, n] : v.rejected.all()) refused += reason + ":" + std::to_string(n) + " ";
    std::string att = "-", hdg = "-", acc = "-", gyro = "-";
    if (v.last_nav) {
      const NavReport& n = *v.last_nav;
      if (n.att_sigma_deg)
        att = fixed((*n.att_sigma_deg)[0], 3) + " " + fixed((*n.att_sigma_deg)[1], 3) + " " +
              fixed((*n.att_sigma_deg)[2], 3);
      char e[32];
      if (n.heading_err_deg) hdg = fixed(*n.heading_err_deg, 3);
      if (n.acc_bias_err_mps2 && std::snprintf(e, sizeof e, "%.2e", *n.acc_bias_err_mps2) > 0) acc = e;
      if (n.gyro_bias_err_radps && std::snprintf(e, sizeof e, "%.2e", *n.gyro_bias_err_radps) > 0) gyro = e;
    }
    std::snprintf(buf, sizeof buf, "%-10s %-6s %-7s %8.1f %-6s %-22s %-18s %-21s %9s %9s %9s %s\n",
                  id.c_str(), v.role.c_str(), v.online ? "online" : "left",
                  v.last_heard_ns ? core.seconds_since_t0(v.last_heard_ns) : 0.0,
                  v.fix ? std::string(to_string(*v.fix)).c_str() : "-", bl.empty() ? "-" : bl.c_str(),
                  used.empty() ? "-" : used.c_str(), att.c_str(), hdg.c_str(), acc.c_str(), gyro.c_str(),
                  refused.empty() ? "-" : refused.c_str());
    out += buf;
  }
  bool header = false;
  for (const auto& [id, v] : core.vehicles()) {
    for (const auto& [name, s] : v.services) {
      if (!header) {
        std::snprintf(buf, sizeof buf, "%-22s %-22s %-11s %-16s %10s %s\n", "service", "alive", "state",
                      "phase", "in_phase_s", "rejections");
        out += buf;
        header = true;
      }
      std::string rejections;
      for (const auto& [reason, n] : s.rejections) rejections += reason + ":" + std::to_string(n) + " ";
      const std::string alive = s.alive ? "yes" : "left (" + std::string(to_string(s.left_reason)) + ")";
      const std::string in_phase =
          s.phase_since_gps_ns > 0 ? fixed(1e-9 * static_cast<double>(now_gps_ns - s.phase_since_gps_ns), 1)
                                   : "-";
      std::snprintf(buf, sizeof buf, "%-22s %-22s %-11s %-16s %10s %s\n", (id + "/" + name).c_str(),
                    alive.c_str(), s.last_status_ns ? std::string(to_string(s.state)).c_str() : "-",
                    s.phase.empty() ? "-" : s.phase.c_str(), in_phase.c_str(),
                    rejections.empty() ? "-" : rejections.c_str());
      out += buf;
    }
  }
  return out;
}

std::string summary_json(const MonitorCore& core, const ReasonCounts& rejections) {
  return JsonLine()
      .add("event", "summary")
      .add("vehicles", static_cast<std::uint64_t>(core.vehicles().size()))
      .add("joins", core.joins())
      .add("leaves", core.leaves())
      .add("nav_states", core.nav_states())
      .add_raw("rejected", json_counts(rejections.all()))
      .str();
}

std::string summary_text(const MonitorCore& core, const ReasonCounts& rejections) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "monitor: done: %zu vehicles seen, %llu joins, %llu leaves, %llu nav/state",
                core.vehicles().size(), static_cast<ull>(core.joins()), static_cast<ull>(core.leaves()),
                static_cast<ull>(core.nav_states()));
  std::string out = buf;
  if (rejections.total() > 0) {
    out += "; refused:";
    for (const auto& [reason, n] : rejections.all()) out += " " + reason + " " + std::to_string(n);
  }
  return out;
}

}  // namespace coopnav::monitor_service
