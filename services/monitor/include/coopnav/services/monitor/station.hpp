// StationFeed: the web ground station's feed, JSON text messages made from the monitor core's
// reports and view (no server, no bus: tested on the step clock). Messages, each one object
// with a "type" (docs/ground-station.md lists their fields):
//   snapshot  the vehicles table, the formations around each chief and the active alarms,
//             every StationConfig::snapshot_interval_s of the monitor's clock
//   bias      a chief's bias estimates per body axis with their sigmas (and errors against
//             truth when scored), at most every bias_interval_s per vehicle
//   event     a vehicle or service joining or leaving, a service's phase changing
//   alarm     an alarm raised or cleared: deputy_lost, cdgnss_float, filter_diverging,
//             filter_realigning, service_down
//   hello     what a client gets first: the last snapshot and the history of the others
// Times are seconds since the core's time origin. Numbers that are not finite are null.
// Not thread-safe: web_station.hpp serialises the calls.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/services/monitor/core.hpp"

namespace coopnav::monitor_service {

struct StationConfig {
  double snapshot_interval_s = 0.25;   // of the monitor's clock
  double bias_interval_s = 0.5;        // bias points per vehicle at most this often (sample time)
  std::size_t history_points = 3000;   // bias points kept for a client that connects later
  std::size_t history_events = 500;    // events and alarm changes kept
  double cdgnss_float_alarm_s = 10.0;  // a deputy's baseline not fixed for this long
  double deputy_lost_s = 5.0;          // a deputy's newest baseline at its chief older than this
  double divergence_window_s = 10.0;   // filter_diverging: this many gate rejections in the window
  std::uint64_t divergence_gate_rejections = 20;
};

struct Alarm {
  std::string kind, vehicle, subject, text;
  std::int64_t since_ns = 0;
};

class StationFeed {
 public:
  explicit StationFeed(StationConfig config = {});
  ~StationFeed();
  StationFeed(StationFeed&&) noexcept;
  StationFeed& operator=(StationFeed&&) noexcept;

  // The messages for every client after one poll of the monitor: its reports, then the alarms
  // raised or cleared, then a snapshot when one is due. Call with the core under the node's lock.
  std::vector<std::string> update(const std::vector<Report>& reports, const MonitorCore& core,
                                  std::int64_t now_gps_ns);
  // The first message for a client that connects now.
  std::string hello() const;
  std::vector<Alarm> active_alarms() const;
  const StationConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::monitor_service
