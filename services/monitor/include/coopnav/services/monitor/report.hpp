// The monitor's output, from the core's reports and view: JSON lines (--json) and the text
// table and log lines. Times are seconds since the core's time origin. Every JSON line is one
// valid object: strings escaped, a missing or non-finite number null or the field left out.
//
//   {"event":"nav",...}      per nav/state (errors against truth only when scored and paired)
//   {"event":"peer",...}     a vehicle joining or leaving gnss/fix or nav/state
//   {"event":"service",...}  a service becoming alive or leaving, with the reason
//   {"event":"phase",...}    a service's vehicle/status naming another phase
//   {"event":"traffic",...}  per vehicle and interval: cumulative counts, what the monitor refused
//   {"event":"health",...}   per service and interval: alive, state, phase, rejections by reason id
//   {"event":"summary",...}  at exit
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "coopnav/services/monitor/core.hpp"

namespace coopnav::monitor_service {

std::string json_line(const Report& r, const MonitorCore& core);
// A log line for the text output; empty for reports the text output does not log (nav/state).
std::string text_line(const Report& r, const MonitorCore& core);

// The per-interval JSON lines: one "traffic" per vehicle, one "health" per service.
std::vector<std::string> interval_json_lines(const MonitorCore& core, std::int64_t now_gps_ns);
// The text table: one row per vehicle, then one per service.
std::string table(const MonitorCore& core, std::int64_t now_gps_ns);

// `rejections`: the core's and the bus's (MonitorNode::all_rejections()).
std::string summary_json(const MonitorCore& core, const ReasonCounts& rejections);
std::string summary_text(const MonitorCore& core, const ReasonCounts& rejections);

}  // namespace coopnav::monitor_service
