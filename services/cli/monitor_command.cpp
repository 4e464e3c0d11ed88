// coopnav monitor: the ground station's view of a domain (services/monitor: the core, its output
// formats and its bus adapter). Options -> configuration -> adapter, polled until --until or a
// stop. It needs only the domain and DDS settings; a scenario adds the time origin of the run
// and the errors against sim/truth. --json (and --log-format json) prints one JSON object per
// line (services/monitor/report.hpp lists them); the text output is a table per --interval.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "coopnav/services/json_line.hpp"
#include "coopnav/services/monitor/foxglove.hpp"
#include "coopnav/services/monitor/node.hpp"
#include "coopnav/services/monitor/report.hpp"
#include "monitor_setup.hpp"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

using monitor_service::MonitorCore;
using monitor_service::MonitorNode;

int run_monitor(const MonitorOptions& opt) {
  swarm::install_stop_handlers();
  const MonitorSetup setup = make_monitor_setup(opt);
  const MonitorLog log{opt.service.log_format == "json"};
  const bool json = opt.json || log.json;  // JSON logs: the table's place is taken by JSON lines too
  const std::string self = opt.service.vehicle.empty() ? "ground" : opt.service.vehicle;
  bus::BusOptions bus_options = swarm::bus_options(opt.service, setup.clock, self);
  bus_options.report_drops_at_close = !log.json;  // its text lines would break the JSON stream
  bus::Bus bus(bus_options);
  MonitorCore core(setup.core);
  MonitorNode node(bus, core, {setup.core.score_against_truth});
  std::unique_ptr<monitor_service::FoxgloveServer> foxglove;
  if (!opt.foxglove_port.empty()) {
    foxglove = std::make_unique<monitor_service::FoxgloveServer>(
        bus, monitor_service::FoxgloveOptions{opt.bind, parse_port(opt.foxglove_port, "--foxglove")});
    log.line("monitor: Foxglove WebSocket on ws://" + opt.bind + ":" + std::to_string(foxglove->port()));
  }
  if (!json) {
    log.line("monitor: domain " + std::to_string(opt.service.domain) + " on " + opt.service.dds + ", clock " +
             setup.clock.spec() +
             (opt.service.scenario.empty() ? ", no scenario" : ", scenario " + opt.service.scenario));
  }

  std::int64_t next_interval_ns = swarm::unix_now_ns();
  while (!swarm::stop_requested()) {
    const std::int64_t now_ns = setup.clock.now_gps_ns();
    if (opt.until_s > 0.0 && core.seconds_since_t0(now_ns) > opt.until_s) break;
    for (const monitor_service::Report& r : node.poll(now_ns)) {
      if (json)
        std::printf("%s\n", monitor_service::json_line(r, core).c_str());
      else if (const std::string l = monitor_service::text_line(r, core); !l.empty())
        std::printf("%s\n", l.c_str());
    }
    // Every interval the cumulative counts per vehicle and the health per service, so that
    // scripts see which streams keep flowing (e.g. baselines while the estimator restarts).
    if (swarm::unix_now_ns() >= next_interval_ns) {
      next_interval_ns += static_cast<std::int64_t>(opt.interval_s * 1e9);
      node.inspect([&](const MonitorCore& c) {
        if (!json) return (void)std::printf("%s", monitor_service::table(c, now_ns).c_str());
        for (const std::string& l : monitor_service::interval_json_lines(c, now_ns))
          std::printf("%s\n", l.c_str());
      });
    }
    std::fflush(stdout);
    swarm::nap_ms(20);
  }
  monitor_service::ReasonCounts rejections = node.all_rejections();
  if (foxglove) rejections.add(foxglove->rejections());
  node.inspect([&](const MonitorCore& c) {
    if (json)
      std::printf("%s\n", monitor_service::summary_json(c, rejections).c_str());
    else
      log.line(monitor_service::summary_text(c, rejections));
  });
  if (log.json) {  // what the bus dropped, per topic, in place of its closing text lines
    for (const bus::TopicCounters& c : bus.counters()) {
      if (c.dropped() == 0) continue;
      services::JsonLine j;
      j.add("event", "bus_drops")
          .add("topic", c.topic)
          .add("accepted", c.accepted)
          .add("dropped", c.dropped());
      std::printf("%s\n", j.str().c_str());
    }
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace

void add_monitor_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<MonitorOptions>();
  CLI::App* cmd =
      app.add_subcommand("monitor", "ground station view: every vehicle and service on the domain");
  swarm::add_service_options(*cmd, opt->service, false);
  cmd->get_option("--scenario")->required(false);  // a domain is enough; a scenario adds truth
  cmd->add_flag("--json", opt->json, "one JSON object per line instead of the table");
  // --log-format (the services' option) json: every line one JSON object (implies --json).
  cmd->add_option("--interval", opt->interval_s, "table refresh, wall seconds")->check(CLI::Range(0.1, 60.0));
  cmd->add_option("--until", opt->until_s,
                  "exit at this time (s since the scenario start, the clock's START, or the monitor's start)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--foxglove", opt->foxglove_port, "serve a Foxglove WebSocket live view on PORT (0: any)")
      ->expected(0, 1)
      ->default_str("8765");
  cmd->add_option("--bind", opt->bind, "address of the live views (default 127.0.0.1: this machine only)");
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      const MonitorLog log{opt->service.log_format == "json"};
      try {
        return run_monitor(*opt);
      } catch (const std::exception& e) {
        log.line(std::string("monitor: ") + e.what(), stderr, "error");
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
