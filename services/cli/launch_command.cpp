// coopnav launch MANIFEST: starts every service of every vehicle of a swarm manifest
// (deploy/swarm/*.yaml) as its own process, prefixes their output, restarts crashed services by
// policy, starts and stops vehicles at their scheduled simulated times (join/leave during a
// run), adds and removes vehicles on request while it runs (`coopnav launch MANIFEST --add ID`
// / `--remove ID` from another shell, through the running launcher's control FIFO), stops
// everything cleanly on SIGINT/SIGTERM, and prints a summary. The manifest, the decisions and
// the processes are services/launch's (coopnav::launch); this file reads the options and the
// scenario and sets up the shared clock.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/services/launch/control.hpp"
#include "coopnav/services/launch/manifest.hpp"
#include "coopnav/services/launch/processes.hpp"
#include "coopnav/services/launch/supervisor.hpp"
#include "coopnav/sim/scenario.hpp"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

struct Options {
  std::string manifest, dds, control, add, remove, add_dds = "cyclone", record;
  double rate = 0.0, duration_s = 0.0;
  bool json = false, dry_run = false;
};

std::string fifo_of(const launch::Manifest& m, const Options& opt) {
  const char* dir = std::getenv("XDG_RUNTIME_DIR");
  return launch::control_path(m.name, opt.control, dir != nullptr ? dir : "");
}

// `--add ID` / `--remove ID`: one line to the running launcher. Exit 1 when none is running.
int send_control(const Options& opt) {
  const launch::Manifest m = launch::load_manifest(opt.manifest);
  launch::ControlRequest r;
  r.verb = opt.add.empty() ? launch::ControlRequest::Verb::remove : launch::ControlRequest::Verb::add;
  r.vehicle = opt.add.empty() ? opt.remove : opt.add;
  r.dds = opt.add_dds;
  const std::string path = fifo_of(m, opt), line = launch::format_control(r);
  if (const std::string error = launch::send_control_line(path, line); !error.empty()) {
    std::fprintf(stderr, "launch: %s: %s\n", m.name.c_str(), error.c_str());
    return 1;
  }
  std::printf("launch: sent '%s' to the launcher of %s (%s)\n", line.c_str(), m.name.c_str(), path.c_str());
  return 0;
}

int run_launch(const Options& opt) {
  swarm::install_stop_handlers();
  launch::Manifest m = launch::load_manifest(opt.manifest);
  if (opt.rate > 0) m.rate = opt.rate;
  if (opt.duration_s > 0) m.duration_s = opt.duration_s;
  const sim::Scenario sc = sim::load_scenario(m.scenario);
  // Every process shares one clock: the scenario starts 3 wall seconds from now (time to
  // load the scenario and discover each other).
  const std::int64_t anchor_ns = swarm::unix_now_ns() + 3'000'000'000;
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", m.rate);
  launch::RunPlan plan;
  plan.clock = std::string("sim:scenario:") + rate + ":" + std::to_string(anchor_ns);
  const swarm::RunClock run_clock =
      swarm::RunClock::parse(plan.clock, gnss::gps_time_from_week_tow(sc.gps_week, sc.start_tow_s));
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  plan.exe = ec ? std::string("coopnav") : exe.string();
  plan.duration_s = launch::run_duration_s(m, sc.duration_s);
  plan.dds_override = opt.dds;
  plan.json_monitor = opt.json;
  plan.record_path = opt.record.empty() ? "" : std::filesystem::absolute(opt.record).string();
  plan.scenario_name = sc.name;
  for (const auto& v : sc.vehicles) plan.vehicles.push_back({v.id, v.role == sim::Role::chief});
  launch::Supervisor supervisor(m, plan);
  std::printf("launch: %s: %zu processes, domain %d, scenario %s, %.0f s at %gx, clock %s\n", m.name.c_str(),
              supervisor.processes().size(), m.domain, sc.name.c_str(), plan.duration_s, m.rate,
              plan.clock.c_str());
  if (opt.dry_run) {
    for (const launch::Process& p : supervisor.processes()) {
      std::printf("launch: %s:", p.label.c_str());
      for (const auto& a : p.argv) std::printf(" %s", a.c_str());
      std::printf("\n");
    }
    return 0;
  }
  // Control FIFO: `coopnav launch MANIFEST --add ID [--vehicle-dds V]` / `--remove ID` write one line here.
  launch::ControlFifo fifo(fifo_of(m, opt));
  if (fifo.ok())
    std::printf("launch: control %s (coopnav launch %s --add ID | --remove ID)\n", fifo.path().c_str(),
                opt.manifest.c_str());
  else
    std::printf("launch: no control FIFO at %s (%s): --add/--remove unavailable\n", fifo.path().c_str(),
                fifo.error().c_str());
  std::fflush(stdout);
  const launch::RunHooks hooks{
      [&] { return static_cast<double>(run_clock.now_gps_ns() - run_clock.start_gps_ns()) * 1e-9; },
      [] { return swarm::stop_requested(); }};
  return launch::run_processes(supervisor, fifo.ok() ? &fifo : nullptr, hooks);
}

}  // namespace

void add_launch_command(CLI::App& app, Registry& registry) {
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
  cmd->add_option("--record", opt->record, "record the flight to this MCAP file (coopnav record)");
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
        return !opt->add.empty() || !opt->remove.empty() ? send_control(*opt) : run_launch(*opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "launch: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
