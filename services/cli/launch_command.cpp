// coopnav launch MANIFEST: starts every service of every vehicle of a swarm manifest
// (deploy/*.yaml) as its own process, prefixes their output, restarts crashed services by
// policy, starts and stops vehicles at their scheduled simulated times (join/leave during a
// run), adds and removes vehicles on request while it runs (`coopnav launch MANIFEST --add ID`
// / `--remove ID` from another shell, through the running launcher's control FIFO), stops
// everything cleanly on SIGINT/SIGTERM, and prints a summary.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/sim/scenario.hpp"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

enum class RestartPolicy { never, on_failure, always };

struct ServiceSpec {
  std::string vehicle, service, dds;
  bool chief = false;
  double start_s = 0.0, stop_s = -1.0;  // simulated seconds; stop < 0: at the end
  std::vector<std::string> extra_args;  // from the vehicle's sources: and args:
};

// A source spec whose argument is a path (ubx:FILE, rinex:OBS,NAV, images:DIR, video:FILE...)
// with each relative path taken from the manifest's folder when it exists there, as for scenario:.
std::string resolve_source_paths(const std::string& spec, const std::filesystem::path& manifest_dir) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return spec;
  const std::string kind = spec.substr(0, colon);
  if (kind != "ubx" && kind != "rtcm3" && kind != "rinex" && kind != "images" && kind != "video") return spec;
  std::string out = spec.substr(0, colon + 1), rest = spec.substr(colon + 1);
  for (std::size_t start = 0; start <= rest.size();) {
    const std::size_t end = std::min(rest.find(',', start), rest.size());
    std::string item = rest.substr(start, end - start);
    if (!item.empty() && std::filesystem::path(item).is_relative() &&
        std::filesystem::exists(manifest_dir / item))
      item = (manifest_dir / item).string();
    out += (start > 0 ? "," : "") + item;
    start = end + 1;
  }
  return out;
}

struct Manifest {
  std::string name, scenario;
  int domain = 0;
  double rate = 1.0, duration_s = 0.0;
  RestartPolicy restart = RestartPolicy::on_failure;
  int max_restarts = 3;
  double restart_delay_s = 1.0;  // wall seconds before a crashed service is started again
  bool monitor = true;
  std::vector<ServiceSpec> services;
};

Manifest load_manifest(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what); };
  Manifest m;
  m.name = root["name"] ? root["name"].as<std::string>() : std::filesystem::path(path).stem().string();
  if (!root["scenario"]) fail("scenario: missing (path of the scenario YAML, relative to the manifest)");
  m.scenario = root["scenario"].as<std::string>();
  if (std::filesystem::path(m.scenario).is_relative()) {
    const auto from_manifest = std::filesystem::path(path).parent_path() / m.scenario;
    if (std::filesystem::exists(from_manifest)) m.scenario = from_manifest.string();
  }
  if (!std::filesystem::exists(m.scenario)) fail("scenario: " + m.scenario + " does not exist");
  if (root["domain"]) m.domain = root["domain"].as<int>();
  if (root["clock_rate"]) m.rate = root["clock_rate"].as<double>();
  if (root["duration_s"]) m.duration_s = root["duration_s"].as<double>();
  if (root["max_restarts"]) m.max_restarts = root["max_restarts"].as<int>();
  if (root["restart_delay_s"]) m.restart_delay_s = root["restart_delay_s"].as<double>();
  if (!(m.restart_delay_s >= 0.0 && m.restart_delay_s < 600.0)) fail("restart_delay_s: expected 0 to 600 s");
  if (root["monitor"]) m.monitor = root["monitor"].as<bool>();
  if (root["restart"]) {
    const auto r = root["restart"].as<std::string>();
    if (r == "never")
      m.restart = RestartPolicy::never;
    else if (r == "on-failure")
      m.restart = RestartPolicy::on_failure;
    else if (r == "always")
      m.restart = RestartPolicy::always;
    else
      fail("restart: expected never, on-failure or always, got '" + r + "'");
  }
  if (!root["vehicles"] || !root["vehicles"].IsSequence() || root["vehicles"].size() == 0)
    fail("vehicles: expected a list");
  for (const auto& v : root["vehicles"]) {
    if (!v["id"]) fail("vehicles: every vehicle needs an id");
    const std::string id = v["id"].as<std::string>();
    const std::string role = v["role"] ? v["role"].as<std::string>() : "deputy";
    if (role != "chief" && role != "deputy") fail("vehicles/" + id + "/role: expected chief or deputy");
    const std::string dds = v["dds"] ? v["dds"].as<std::string>() : "cyclone";
    if (dds != "cyclone" && dds != "fastdds") fail("vehicles/" + id + "/dds: expected cyclone or fastdds");
    std::vector<std::string> services;
    if (v["services"]) {
      for (const auto& s : v["services"]) services.push_back(s.as<std::string>());
    } else if (role == "chief") {
      services = {"sensors", "gnss", "vision", "estimator"};
    } else {
      services = {"gnss"};
    }
    auto known_service = [&](const std::string& s, const std::string& where) {
      if (s != "sensors" && s != "gnss" && s != "vision" && s != "estimator")
        fail("vehicles/" + id + "/" + where + ": unknown service '" + s +
             "' (sensors, gnss, vision, estimator)");
    };
    // sources: {gnss: SPEC, vision: SPEC} -> gnss --source SPEC, vision --frames SPEC;
    // args: {SERVICE: [ARG...]} -> appended to that service's command line.
    std::map<std::string, std::vector<std::string>> extra;
    if (const YAML::Node src = v["sources"]) {
      if (!src.IsMap()) fail("vehicles/" + id + "/sources: expected a map, e.g. {gnss: 'ubx:log.ubx'}");
      for (const auto& kv : src) {
        const std::string service = kv.first.as<std::string>();
        if (service != "gnss" && service != "vision")
          fail("vehicles/" + id + "/sources: '" + service +
               "' takes no source (gnss: --source, vision: --frames)");
        const std::string spec =
            resolve_source_paths(kv.second.as<std::string>(), std::filesystem::path(path).parent_path());
        extra[service].insert(extra[service].end(), {service == "gnss" ? "--source" : "--frames", spec});
      }
    }
    if (const YAML::Node args = v["args"]) {
      if (!args.IsMap()) fail("vehicles/" + id + "/args: expected a map of service to argument list");
      for (const auto& kv : args) {
        const std::string service = kv.first.as<std::string>();
        known_service(service, "args");
        if (!kv.second.IsSequence())
          fail("vehicles/" + id + "/args/" + service + ": expected a list of arguments");
        for (const auto& a : kv.second) extra[service].push_back(a.as<std::string>());
      }
    }
    for (const auto& s : services) {
      known_service(s, "services");
      ServiceSpec spec{id,
                       s,
                       dds,
                       role == "chief",
                       v["start_s"] ? v["start_s"].as<double>() : 0.0,
                       v["stop_s"] ? v["stop_s"].as<double>() : -1.0,
                       extra[s]};
      m.services.push_back(spec);
    }
    for (const auto& [service, unused] : extra)
      if (std::find(services.begin(), services.end(), service) == services.end())
        fail("vehicles/" + id + ": sources/args for '" + service + "', which the vehicle does not run");
  }
  return m;
}

struct Child {
  std::string label;
  std::vector<std::string> argv;
  ServiceSpec spec;
  pid_t pid = -1;
  int out_fd = -1;
  std::string pending;
  int starts = 0, crashes = 0;
  int last_status = 0;
  bool finished = false, scheduled_stop = false, restart_pending = false;
  std::int64_t restart_at_ns = 0;
};

std::string self_exe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("coopnav") : p.string();
}

void start_child(Child& c) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    setpgid(0, 0);  // a terminal's Ctrl-C goes to the launcher, which stops the children in order
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // and a launcher that dies takes its children with it
    if (getppid() == 1) _exit(1);
    std::vector<char*> args;
    for (auto& a : c.argv) args.push_back(a.data());
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.out_fd = fds[0];
  c.pending.clear();
  ++c.starts;
  std::printf("launch: started %s (pid %d)%s\n", c.label.c_str(), pid, c.starts > 1 ? " again" : "");
  std::fflush(stdout);
}

void drain(Child& c, bool flush) {
  if (c.out_fd < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(c.out_fd, buf, sizeof buf);
    if (n > 0) {
      c.pending.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {
      close(c.out_fd);
      c.out_fd = -1;
      flush = true;
    }
    break;
  }
  std::size_t pos;
  while ((pos = c.pending.find('\n')) != std::string::npos) {
    std::printf("[%s] %s\n", c.label.c_str(), c.pending.substr(0, pos).c_str());
    c.pending.erase(0, pos + 1);
  }
  if (flush && !c.pending.empty()) {
    std::printf("[%s] %s\n", c.label.c_str(), c.pending.c_str());
    c.pending.clear();
  }
  std::fflush(stdout);
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// The control FIFO of a manifest's launcher: given, or one per manifest name in the runtime directory.
std::string control_path(const Manifest& m, const std::string& given) {
  if (!given.empty()) return given;
  const char* dir = std::getenv("XDG_RUNTIME_DIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/coopnav-launch-" + m.name + ".ctl";
}

// `--add ID` / `--remove ID`: one line to the running launcher. Exit 1 when none is running.
int send_control(const std::string& manifest_path, const std::string& control, const std::string& line) {
  const Manifest m = load_manifest(manifest_path);
  const std::string path = control_path(m, control);
  const int fd = open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    std::fprintf(stderr, "launch: no launcher of %s is listening on %s (%s)\n", m.name.c_str(), path.c_str(),
                 std::strerror(errno));
    return 1;
  }
  const std::string text = line + "\n";
  const ssize_t n = write(fd, text.data(), text.size());
  close(fd);
  if (n != static_cast<ssize_t>(text.size())) {
    std::fprintf(stderr, "launch: writing to %s: %s\n", path.c_str(), std::strerror(errno));
    return 1;
  }
  std::printf("launch: sent '%s' to the launcher of %s (%s)\n", line.c_str(), m.name.c_str(), path.c_str());
  return 0;
}

int run_launch(const std::string& manifest_path, double rate_override, double duration_override,
               const std::string& dds_override, bool json_monitor, const std::string& control, bool dry_run) {
  swarm::install_stop_handlers();
  Manifest m = load_manifest(manifest_path);
  if (rate_override > 0) m.rate = rate_override;
  if (duration_override > 0) m.duration_s = duration_override;
  const sim::Scenario sc = sim::load_scenario(m.scenario);
  const double duration = m.duration_s > 0 ? std::min(m.duration_s, sc.duration_s) : sc.duration_s;
  // Every process shares one clock: the scenario starts 3 wall seconds from now (time to
  // load the scenario and discover each other).
  const std::int64_t anchor_ns = swarm::unix_now_ns() + 3'000'000'000;
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", m.rate);
  const std::string clock = std::string("sim:scenario:") + rate + ":" + std::to_string(anchor_ns);
  const swarm::RunClock run_clock =
      swarm::RunClock::parse(clock, gnss::gps_time_from_week_tow(sc.gps_week, sc.start_tow_s));
  const std::string exe = self_exe();
  char dur[32];
  std::snprintf(dur, sizeof dur, "%g", duration);

  auto make_child = [&](const ServiceSpec& s, const std::string& dds_name) {
    Child c;
    c.spec = s;
    c.label = s.vehicle + "/" + s.service;
    const std::string dds = dds_override.empty() ? dds_name : dds_override;
    c.argv = {exe,          s.service, "--vehicle",  s.vehicle,  "--domain", std::to_string(m.domain),
              "--dds",      dds,       "--scenario", m.scenario, "--clock",  clock,
              "--duration", dur};
    if (s.service == "gnss" && s.chief) c.argv.push_back("--cdgnss");
    c.argv.insert(c.argv.end(), s.extra_args.begin(), s.extra_args.end());
    return c;
  };
  std::vector<Child> children;
  for (const auto& s : m.services) children.push_back(make_child(s, s.dds));
  if (m.monitor) {
    Child c;
    c.label = "ground/monitor";
    c.spec.vehicle = "ground";
    c.spec.service = "monitor";
    c.argv = {exe,       "monitor", "--domain", std::to_string(m.domain),      "--scenario", m.scenario,
              "--clock", clock,     "--until",  std::to_string(duration + 1.0)};
    if (json_monitor) c.argv.push_back("--json");
    children.push_back(std::move(c));
  }
  std::printf("launch: %s: %zu processes, domain %d, scenario %s, %.0f s at %gx, clock %s\n", m.name.c_str(),
              children.size(), m.domain, sc.name.c_str(), duration, m.rate, clock.c_str());
  std::fflush(stdout);
  if (dry_run) {
    for (const Child& c : children) {
      std::printf("launch: %s:", c.label.c_str());
      for (const auto& a : c.argv) std::printf(" %s", a.c_str());
      std::printf("\n");
    }
    return 0;
  }

  // Control FIFO: `coopnav launch MANIFEST --add ID [--vehicle-dds V]` / `--remove ID` write one line here.
  const std::string fifo = control_path(m, control);
  unlink(fifo.c_str());
  int control_fd = -1, control_keep_fd = -1;
  if (mkfifo(fifo.c_str(), 0600) == 0) {
    control_fd = open(fifo.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    control_keep_fd = open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);  // no EOF when a client closes
    std::printf("launch: control %s (coopnav launch %s --add ID | --remove ID)\n", fifo.c_str(),
                manifest_path.c_str());
  } else {
    std::printf("launch: no control FIFO at %s (%s): --add/--remove unavailable\n", fifo.c_str(),
                std::strerror(errno));
  }
  std::fflush(stdout);
  std::string control_pending;
  std::uint64_t control_rejected = 0;
  bool stopping = false;
  auto running_vehicle = [&](const std::string& id) {
    for (const auto& c : children)
      if (c.spec.vehicle == id && !c.finished && !c.scheduled_stop) return true;
    return false;
  };
  auto handle_control = [&](const std::string& line, double t) {
    char verb[16] = {}, id[128] = {}, vendor[32] = {};
    const int n = std::sscanf(line.c_str(), "%15s %127s %31s", verb, id, vendor);
    const sim::VehicleSpec* v = nullptr;
    for (const auto& x : sc.vehicles)
      if (n >= 2 && x.id == id) v = &x;
    auto reject = [&](const std::string& why) {
      ++control_rejected;
      std::printf("launch: control '%s' rejected: %s\n", line.c_str(), why.c_str());
    };
    if (n < 2 || (std::strcmp(verb, "add") != 0 && std::strcmp(verb, "remove") != 0))
      return reject("expected 'add ID [VENDOR]' or 'remove ID'");
    if (std::strcmp(verb, "add") == 0) {
      if (v == nullptr) return reject(std::string(id) + " is not a vehicle of scenario " + sc.name);
      if (v->role == sim::Role::chief) return reject("the chief is part of the manifest; add deputies");
      if (running_vehicle(id)) return reject(std::string(id) + " is running already");
      const std::string dds = n >= 3 ? vendor : "cyclone";
      if (dds != "cyclone" && dds != "fastdds")
        return reject("vendor '" + dds + "': expected cyclone or fastdds");
      if (stopping || t >= duration) return reject("the run is ending");
      std::printf("launch: %s joins at t=%.1f s (added, %s)\n", id, t, dds.c_str());
      ServiceSpec spec{id, "gnss", dds, false, t, -1.0, {}};
      children.push_back(make_child(spec, dds));
      start_child(children.back());
      return;
    }
    bool any = false;
    for (auto& c : children) {
      if (c.spec.vehicle != id || c.finished || c.scheduled_stop) continue;
      if (c.spec.chief) return reject("the chief cannot be removed; stop the launcher");
      any = true;
      c.scheduled_stop = true;
      c.restart_pending = false;
      if (c.pid > 0)
        kill(c.pid, SIGTERM);
      else
        c.finished = true;
    }
    if (!any) return reject(std::string(id) + " is not running");
    std::printf("launch: %s leaves at t=%.1f s (removed)\n", id, t);
  };

  std::int64_t stop_deadline_ns = 0;
  while (true) {
    const double t = static_cast<double>(run_clock.now_gps_ns() - run_clock.start_gps_ns()) * 1e-9;
    if (control_fd >= 0) {
      char buf[512];
      ssize_t n;
      while ((n = read(control_fd, buf, sizeof buf)) > 0)
        control_pending.append(buf, static_cast<std::size_t>(n));
      std::size_t pos;
      while ((pos = control_pending.find('\n')) != std::string::npos) {
        const std::string line = control_pending.substr(0, pos);
        control_pending.erase(0, pos + 1);
        if (!line.empty()) handle_control(line, t);
      }
      if (control_pending.size() > 4096) {
        ++control_rejected;
        control_pending.clear();
      }
      std::fflush(stdout);
    }
    if (swarm::stop_requested() && !stopping) {
      stopping = true;
      stop_deadline_ns = swarm::unix_now_ns() + 5'000'000'000;
      std::printf("launch: stopping every process\n");
      for (auto& c : children)
        if (c.pid > 0) kill(c.pid, SIGTERM);
    }
    if (stopping && swarm::unix_now_ns() > stop_deadline_ns) {
      for (auto& c : children)
        if (c.pid > 0) kill(c.pid, SIGKILL);
    }
    for (auto& c : children) {
      if (!stopping && c.restart_pending && swarm::unix_now_ns() >= c.restart_at_ns) {
        c.restart_pending = false;
        start_child(c);
      }
      if (!stopping && c.pid < 0 && !c.restart_pending && c.starts == 0 && !c.finished && !c.scheduled_stop &&
          t >= c.spec.start_s - 0.5 * m.rate && (c.spec.stop_s < 0 || t < c.spec.stop_s)) {
        start_child(c);
      }
      if (!stopping && c.pid > 0 && c.spec.stop_s >= 0 && t >= c.spec.stop_s && !c.scheduled_stop) {
        std::printf("launch: %s leaves at t=%.1f s (scheduled)\n", c.label.c_str(), t);
        c.scheduled_stop = true;
        kill(c.pid, SIGTERM);
      }
    }
    std::vector<pollfd> fds;
    for (auto& c : children)
      if (c.out_fd >= 0) fds.push_back({c.out_fd, POLLIN, 0});
    if (!fds.empty())
      poll(fds.data(), fds.size(), 20);
    else
      swarm::nap_ms(20);
    for (auto& c : children) drain(c, false);
    bool any_running = false;
    for (auto& c : children) {
      if (c.pid < 0) continue;
      int status = 0;
      const pid_t r = waitpid(c.pid, &status, WNOHANG);
      if (r != c.pid) {
        any_running = true;
        continue;
      }
      drain(c, true);
      c.pid = -1;
      c.last_status = status;
      const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
      std::printf("launch: %s ended: %s\n", c.label.c_str(), describe(status).c_str());
      if (failed && !stopping && !c.scheduled_stop) ++c.crashes;
      const bool restart =
          !stopping && !c.scheduled_stop && t < duration &&
          (m.restart == RestartPolicy::always || (m.restart == RestartPolicy::on_failure && failed)) &&
          c.crashes <= m.max_restarts;
      if (restart) {
        c.restart_pending = true;
        c.restart_at_ns = swarm::unix_now_ns() + static_cast<std::int64_t>(m.restart_delay_s * 1e9);
        std::printf("launch: restarting %s in %.1f s (crash %d of at most %d)\n", c.label.c_str(),
                    m.restart_delay_s, c.crashes, m.max_restarts);
        any_running = true;
      } else {
        c.finished = true;
      }
    }
    bool pending = false;
    for (auto& c : children)
      if ((c.pid < 0 && !c.finished && !stopping) || (c.restart_pending && !stopping)) pending = true;
    if (!any_running && (!pending || stopping)) break;
  }
  if (control_fd >= 0) {
    close(control_fd);
    close(control_keep_fd);
    unlink(fifo.c_str());
  }
  std::printf("launch: summary of %s\n", m.name.c_str());
  if (control_rejected > 0)
    std::printf("launch:   %llu control requests rejected\n",
                static_cast<unsigned long long>(control_rejected));
  int failures = 0;
  for (const auto& c : children) {
    const bool ok = c.starts > 0 && WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0;
    const bool stopped_by_us = stopping || c.scheduled_stop;
    if (!ok && !stopped_by_us) ++failures;
    std::printf("launch:   %-22s starts %d crashes %d last %s\n", c.label.c_str(), c.starts, c.crashes,
                c.starts ? describe(c.last_status).c_str() : "never started");
  }
  std::fflush(stdout);
  return failures == 0 ? 0 : 1;
}

}  // namespace

void add_launch_command(CLI::App& app, Registry& registry) {
  struct Options {
    std::string manifest, dds, control, add, remove, add_dds = "cyclone";
    double rate = 0.0, duration_s = 0.0;
    bool json = false, dry_run = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("launch", "start a swarm manifest (deploy/*.yaml): every service a process");
  cmd->add_option("manifest", opt->manifest, "swarm manifest YAML")->required()->check(CLI::ExistingFile);
  cmd->add_option("--rate", opt->rate, "override the manifest's clock rate")->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--duration", opt->duration_s, "override the simulated duration, s")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--dds", opt->dds, "run every vehicle on this vendor")
      ->check(CLI::IsMember({"cyclone", "fastdds"}));
  cmd->add_flag("--json", opt->json, "the monitor prints JSON lines instead of the table");
  cmd->add_flag("--dry-run", opt->dry_run,
                "print every process's command line and exit without starting any");
  cmd->add_option("--control", opt->control,
                  "control FIFO (default: $XDG_RUNTIME_DIR or /tmp, coopnav-launch-NAME.ctl)");
  auto* add = cmd->add_option(
      "--add", opt->add, "ask the running launcher of MANIFEST to start this deputy (from the scenario)");
  auto* remove =
      cmd->add_option("--remove", opt->remove, "ask the running launcher of MANIFEST to stop this deputy");
  add->excludes(remove);
  cmd->add_option("--vehicle-dds", opt->add_dds, "vendor of the vehicle --add starts")
      ->check(CLI::IsMember({"cyclone", "fastdds"}));
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        if (!opt->add.empty())
          return send_control(opt->manifest, opt->control, "add " + opt->add + " " + opt->add_dds);
        if (!opt->remove.empty()) return send_control(opt->manifest, opt->control, "remove " + opt->remove);
        return run_launch(opt->manifest, opt->rate, opt->duration_s, opt->dds, opt->json, opt->control,
                          opt->dry_run);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "launch: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
