#include "monitor_setup.hpp"

#include <algorithm>
#include <stdexcept>

namespace coopnav::cli {

MonitorSetup make_monitor_setup(const MonitorOptions& opt) {
  MonitorSetup s;
  if (!opt.service.scenario.empty()) {
    const swarm::SimContext ctx = swarm::load_sim(opt.service, false);
    s.clock = ctx.clock;
    s.core.t0_gps_ns = ctx.t0_gps_ns;
    s.core.score_against_truth = true;
  } else {
    // Without a scenario the default clock means the system's; a simulated one starts at START.
    const std::string spec = opt.service.clock == "sim:scenario" ? "system" : opt.service.clock;
    if (spec.find("scenario") != std::string::npos)
      throw std::runtime_error("--clock: 'scenario' needs a --scenario");
    s.clock = swarm::RunClock::parse(spec, 0);
    s.core.t0_gps_ns = s.clock.simulated() ? s.clock.start_gps_ns() : 0;  // 0: when the monitor starts
  }
  // The services' status and the data's transport run on wall time: the limits scale with the rate.
  const double scale = std::max(1.0, s.clock.rate());
  s.core.status_timeout_ns = static_cast<std::int64_t>(5e9 * scale);
  s.core.min_heartbeat_timeout_ns = static_cast<std::int64_t>(1e9 * scale);
  s.core.late_after_ns = static_cast<std::int64_t>(2e9 * scale);
  s.core.stale_after_ns = static_cast<std::int64_t>(30e9 * scale);
  return s;
}

std::uint16_t parse_port(const std::string& value, const std::string& option) {
  std::size_t used = 0;
  int port = -1;
  try {
    port = std::stoi(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || port < 0 || port > 65535)
    throw std::runtime_error(option + ": '" + value + "' is not a port (0..65535)");
  return static_cast<std::uint16_t>(port);
}

}  // namespace coopnav::cli
