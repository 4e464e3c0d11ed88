// coopnav launch MANIFEST: starts every service of every vehicle of a swarm manifest
// (deploy/*.yaml) as its own process, prefixes their output, restarts crashed services by
// policy, starts and stops vehicles at their scheduled simulated times (join/leave during a
// run), stops everything cleanly on SIGINT/SIGTERM, and prints a summary.
#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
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
};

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
    if (r == "never") m.restart = RestartPolicy::never;
    else if (r == "on-failure") m.restart = RestartPolicy::on_failure;
    else if (r == "always") m.restart = RestartPolicy::always;
    else fail("restart: expected never, on-failure or always, got '" + r + "'");
  }
  if (!root["vehicles"] || !root["vehicles"].IsSequence() || root["vehicles"].size() == 0) fail("vehicles: expected a list");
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
    for (const auto& s : services) {
      if (s != "sensors" && s != "gnss" && s != "vision" && s != "estimator")
        fail("vehicles/" + id + "/services: unknown service '" + s + "' (sensors, gnss, vision, estimator)");
      ServiceSpec spec{id, s, dds, role == "chief", v["start_s"] ? v["start_s"].as<double>() : 0.0,
                       v["stop_s"] ? v["stop_s"].as<double>() : -1.0};
      m.services.push_back(spec);
    }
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

int run_launch(const std::string& manifest_path, double rate_override, double duration_override, const std::string& dds_override,
               bool json_monitor) {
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

  std::vector<Child> children;
  for (const auto& s : m.services) {
    Child c;
    c.spec = s;
    c.label = s.vehicle + "/" + s.service;
    const std::string dds = dds_override.empty() ? s.dds : dds_override;
    c.argv = {exe, s.service, "--vehicle", s.vehicle, "--domain", std::to_string(m.domain), "--dds", dds,
              "--scenario", m.scenario, "--clock", clock, "--duration", dur};
    if (s.service == "gnss" && s.chief) c.argv.push_back("--cdgnss");
    children.push_back(std::move(c));
  }
  if (m.monitor) {
    Child c;
    c.label = "ground/monitor";
    c.spec.vehicle = "ground";
    c.spec.service = "monitor";
    c.argv = {exe, "monitor", "--domain", std::to_string(m.domain), "--scenario", m.scenario, "--clock", clock, "--until",
              std::to_string(duration + 1.0)};
    if (json_monitor) c.argv.push_back("--json");
    children.push_back(std::move(c));
  }
  std::printf("launch: %s: %zu processes, domain %d, scenario %s, %.0f s at %gx, clock %s\n", m.name.c_str(), children.size(),
              m.domain, sc.name.c_str(), duration, m.rate, clock.c_str());
  std::fflush(stdout);

  bool stopping = false;
  std::int64_t stop_deadline_ns = 0;
  while (true) {
    const double t = static_cast<double>(run_clock.now_gps_ns() - run_clock.start_gps_ns()) * 1e-9;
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
      if (!stopping && c.pid < 0 && !c.restart_pending && c.starts == 0 && !c.finished && !c.scheduled_stop && t >= c.spec.start_s - 0.5 * m.rate &&
          (c.spec.stop_s < 0 || t < c.spec.stop_s)) {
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
    if (!fds.empty()) poll(fds.data(), fds.size(), 20);
    else swarm::nap_ms(20);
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
      const bool restart = !stopping && !c.scheduled_stop && t < duration &&
                           (m.restart == RestartPolicy::always || (m.restart == RestartPolicy::on_failure && failed)) &&
                           c.crashes <= m.max_restarts;
      if (restart) {
        c.restart_pending = true;
        c.restart_at_ns = swarm::unix_now_ns() + static_cast<std::int64_t>(m.restart_delay_s * 1e9);
        std::printf("launch: restarting %s in %.1f s (crash %d of at most %d)\n", c.label.c_str(), m.restart_delay_s, c.crashes,
                    m.max_restarts);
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
  std::printf("launch: summary of %s\n", m.name.c_str());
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
    std::string manifest, dds;
    double rate = 0.0, duration_s = 0.0;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("launch", "start a swarm manifest (deploy/*.yaml): every service a process");
  cmd->add_option("manifest", opt->manifest, "swarm manifest YAML")->required()->check(CLI::ExistingFile);
  cmd->add_option("--rate", opt->rate, "override the manifest's clock rate")->check(CLI::Range(0.01, 1000.0));
  cmd->add_option("--duration", opt->duration_s, "override the simulated duration, s")->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--dds", opt->dds, "run every vehicle on this vendor")->check(CLI::IsMember({"cyclone", "fastdds"}));
  cmd->add_flag("--json", opt->json, "the monitor prints JSON lines instead of the table");
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_launch(opt->manifest, opt->rate, opt->duration_s, opt->dds, opt->json);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "launch: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
