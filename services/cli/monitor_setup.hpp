// The monitor command's options and what they configure: the run clock and the core's limits,
// from a scenario (its clock, time origin and truth scoring) or from the domain alone.
#pragma once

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
  double until_s = 0.0;  // simulated seconds since the time origin; 0: until a signal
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

}  // namespace coopnav::cli
