#include "coopnav/services/launch/supervisor.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <utility>

namespace coopnav::launch {
namespace {

__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

Action report(std::string text) { return {Action::Kind::report, 0, std::move(text)}; }

}  // namespace

std::string describe(ExitStatus s) {
  if (s.signal != 0) return std::string("killed by ") + strsignal(s.signal);
  return "exit " + std::to_string(s.code);
}

std::vector<std::string> service_command(const ServiceSpec& s, const Manifest& m, const RunPlan& plan) {
  std::vector<std::string> argv{plan.exe,     s.service,
                                "--vehicle",  s.vehicle,
                                "--domain",   std::to_string(m.domain),
                                "--dds",      plan.dds_override.empty() ? s.dds : plan.dds_override,
                                "--scenario", m.scenario,
                                "--clock",    plan.clock,
                                "--duration", format("%g", plan.duration_s)};
  if (s.service == "gnss" && s.chief) argv.push_back("--cdgnss");
  argv.insert(argv.end(), s.extra_args.begin(), s.extra_args.end());
  return argv;
}

std::vector<std::string> monitor_command(const Manifest& m, const RunPlan& plan) {
  std::vector<std::string> argv{plan.exe,     "monitor",
                                "--domain",   std::to_string(m.domain),
                                "--scenario", m.scenario,
                                "--clock",    plan.clock,
                                "--until",    std::to_string(plan.duration_s + 1.0)};
  if (plan.json_monitor) argv.push_back("--json");
  return argv;
}

std::vector<std::string> record_command(const Manifest& m, const RunPlan& plan) {
  // Every topic, on the run's clock (its bus refuses samples stamped far from its own time), until
  // a second after the run's end, as the monitor.
  return {plan.exe,         "record",   "--out",
          plan.record_path, "--domain", std::to_string(m.domain),
          "--scenario",     m.scenario, "--clock",
          plan.clock,       "--until",  std::to_string(plan.duration_s + 1.0)};
}

Supervisor::Supervisor(Manifest m, RunPlan plan) : m_(std::move(m)), plan_(std::move(plan)) {
  for (const ServiceSpec& s : m_.services) {
    Process p;
    p.label = s.label();
    p.spec = s;
    p.argv = service_command(s, m_, plan_);
    processes_.push_back(std::move(p));
  }
  if (m_.monitor) {
    Process p;
    p.spec.vehicle = "ground";
    p.spec.service = "monitor";
    p.label = p.spec.label();
    p.argv = monitor_command(m_, plan_);
    processes_.push_back(std::move(p));
  }
  if (!plan_.record_path.empty()) {
    Process p;
    p.spec.vehicle = "ground";
    p.spec.service = "record";
    p.label = p.spec.label();
    p.argv = record_command(m_, plan_);
    processes_.push_back(std::move(p));
  }
}

Action Supervisor::start(std::size_t p) {
  processes_[p].running = true;
  ++processes_[p].starts;
  return {Action::Kind::start, p, {}};
}

std::vector<Action> Supervisor::tick(const Now& now) {
  std::vector<Action> out;
  if (stopping_) {
    if (now.wall_ns >= kill_at_wall_ns_)
      for (std::size_t i = 0; i < processes_.size(); ++i)
        if (processes_[i].running && !processes_[i].killed) {
          processes_[i].killed = true;
          out.push_back({Action::Kind::kill, i, {}});
        }
    return out;
  }
  for (std::size_t i = 0; i < processes_.size(); ++i) {
    Process& c = processes_[i];
    if (c.restart_pending && now.wall_ns >= c.restart_at_wall_ns) {
      c.restart_pending = false;
      out.push_back(start(i));
    }
    if (!c.running && !c.restart_pending && c.starts == 0 && !c.finished && !c.stop_asked) {
      if ((c.spec.stop_s >= 0 && now.run_s >= c.spec.stop_s) || now.run_s >= plan_.duration_s) {
        c.finished = true;
        out.push_back(
            report(format("%s not started: its start at t=%.1f s is past %s", c.label.c_str(), c.spec.start_s,
                          now.run_s >= plan_.duration_s ? "the run's end" : "its stop_s")));
      } else if (now.run_s >= c.spec.start_s - 0.5 * m_.rate) {
        out.push_back(start(i));
      }
    }
    if (c.running && c.spec.stop_s >= 0 && now.run_s >= c.spec.stop_s && !c.stop_asked) {
      out.push_back(report(format("%s leaves at t=%.1f s (scheduled)", c.label.c_str(), now.run_s)));
      c.stop_asked = true;
      out.push_back({Action::Kind::terminate, i, {}});
    }
  }
  return out;
}

std::vector<Action> Supervisor::exited(std::size_t p, ExitStatus s, const Now& now) {
  Process& c = processes_.at(p);
  c.running = false;
  c.last = s;
  std::vector<Action> out{report(c.label + " ended: " + describe(s))};
  const bool failed = !s.success();
  const bool on_its_own = !stopping_ && !c.stop_asked;
  if (failed && on_its_own) ++c.crashes;
  const bool policy =
      m_.restart == RestartPolicy::always || (m_.restart == RestartPolicy::on_failure && failed);
  if (on_its_own && now.run_s < plan_.duration_s && policy && c.crashes <= m_.max_restarts) {
    c.restart_pending = true;
    c.restart_at_wall_ns = now.wall_ns + static_cast<std::int64_t>(m_.restart_delay_s * 1e9);
    out.push_back(report(format("restarting %s in %.1f s (crash %d of at most %d)", c.label.c_str(),
                                m_.restart_delay_s, c.crashes, m_.max_restarts)));
  } else {
    c.finished = true;
    if (on_its_own && policy && c.crashes > m_.max_restarts)
      out.push_back(report(format("%s not restarted: crash %d, more than max_restarts %d", c.label.c_str(),
                                  c.crashes, m_.max_restarts)));
  }
  return out;
}

bool Supervisor::vehicle_active(const std::string& id) const {
  for (const auto& c : processes_)
    if (c.spec.vehicle == id && !c.finished && !c.stop_asked) return true;
  return false;
}

Action Supervisor::reject(std::string_view line, const std::string& why) {
  ++control_rejected_;
  return report("control '" + std::string(line) + "' rejected: " + why);
}

std::vector<Action> Supervisor::control(std::string_view line, const Now& now) {
  const ParsedControl parsed = parse_control(line);
  if (!parsed.request) return {reject(line, parsed.error)};
  const ControlRequest& r = *parsed.request;
  const std::string& id = r.vehicle;
  if (r.verb == ControlRequest::Verb::add) {
    const ScenarioVehicle* v = nullptr;
    for (const auto& x : plan_.vehicles)
      if (x.id == id) v = &x;
    if (v == nullptr) return {reject(line, id + " is not a vehicle of scenario " + plan_.scenario_name)};
    if (v->chief) return {reject(line, "the chief is part of the manifest; add deputies")};
    if (vehicle_active(id)) return {reject(line, id + " is running already")};
    if (stopping_ || now.run_s >= plan_.duration_s) return {reject(line, "the run is ending")};
    Process p;
    p.spec = ServiceSpec{id, "gnss", r.dds, false, now.run_s, -1.0, {}};
    p.label = p.spec.label();
    p.argv = service_command(p.spec, m_, plan_);
    processes_.push_back(std::move(p));
    return {report(format("%s joins at t=%.1f s (added, %s)", id.c_str(), now.run_s, r.dds.c_str())),
            start(processes_.size() - 1)};
  }
  for (const auto& c : processes_)
    if (c.spec.vehicle == id && c.spec.chief)
      return {reject(line, "the chief cannot be removed; stop the launcher")};
  std::vector<Action> out{report(format("%s leaves at t=%.1f s (removed)", id.c_str(), now.run_s))};
  bool any = false;
  for (std::size_t i = 0; i < processes_.size(); ++i) {
    Process& c = processes_[i];
    if (c.spec.vehicle != id || c.finished || c.stop_asked) continue;
    any = true;
    c.stop_asked = true;
    c.restart_pending = false;
    if (c.running)
      out.push_back({Action::Kind::terminate, i, {}});
    else
      c.finished = true;
  }
  if (!any) return {reject(line, id + " is not running")};
  return out;
}

std::vector<Action> Supervisor::control_overflow() {
  ++control_rejected_;
  return {report("control line longer than the limit dropped")};
}

std::vector<Action> Supervisor::stop(const Now& now) {
  if (stopping_) return {};
  stopping_ = true;
  kill_at_wall_ns_ = now.wall_ns + static_cast<std::int64_t>(plan_.kill_after_s * 1e9);
  std::vector<Action> out{report("stopping every process")};
  for (std::size_t i = 0; i < processes_.size(); ++i)
    if (processes_[i].running) out.push_back({Action::Kind::terminate, i, {}});
  return out;
}

bool Supervisor::done() const {
  for (const auto& c : processes_)
    if (c.running) return false;
  if (stopping_) return true;
  for (const auto& c : processes_)
    if (!c.finished) return false;
  return true;
}

std::vector<std::string> Supervisor::summary() const {
  std::vector<std::string> out{"summary of " + m_.name};
  if (control_rejected_ > 0)
    out.push_back(
        format("  %llu control requests rejected", static_cast<unsigned long long>(control_rejected_)));
  for (const auto& c : processes_)
    out.push_back(format("  %-22s starts %d crashes %d last %s", c.label.c_str(), c.starts, c.crashes,
                         c.starts > 0 ? describe(c.last).c_str() : "never started"));
  return out;
}

int Supervisor::exit_code() const {
  for (const auto& c : processes_)
    if (c.starts > 0 && !c.last.success() && !stopping_ && !c.stop_asked) return 1;
  return 0;
}

}  // namespace coopnav::launch
