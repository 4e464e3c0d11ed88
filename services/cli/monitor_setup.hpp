// The monitor command's options and what they configure: the run clock and the core's limits,
// from a scenario (its clock, time origin and truth scoring) or from the domain alone.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "coopnav/services/json_line.hpp"
#include "coopnav/services/monitor/core.hpp"
#include "swarm.hpp"

namespace coopnav::cli {

struct MonitorOptions {
  swarm::ServiceOptions service;
  bool json = false;
  double interval_s = 1.0;
  double until_s = 0.0;                 // simulated seconds since the time origin; 0: until a signal
  std::string foxglove_port, web_port;  // "": not served; "0": any free port
  std::string bind = "127.0.0.1";
};

// Log lines: as text, or each one JSON object when --log-format json.
struct MonitorLog {
  bool json = false;
  void line(const std::string& text, FILE* to = stdout, const char* level = "info") const {
    const std::string out = json ? services::json_log_line("monitor", level, text) : text;
    std::fprintf(to, "%s\n", out.c_str());
    std::fflush(to);
  }
};

struct MonitorSetup {
  swarm::RunClock clock;
  monitor_service::CoreConfig core;
};

// Throws std::runtime_error (a scenario clock without a scenario) or what the scenario loader throws.
MonitorSetup make_monitor_setup(const MonitorOptions& opt);

// A port option's value (0..65535); throws std::runtime_error naming the option otherwise.
std::uint16_t parse_port(const std::string& value, const std::string& option);

}  // namespace coopnav::cli
