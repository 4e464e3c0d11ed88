// Shared plumbing of the live swarm services (coopnav sensors|gnss|vision|estimator|monitor):
// the options every service takes, the run clock, the bus, the scenario streams, and stop signals.
#pragma once

#include <CLI/App.hpp>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "coopnav/bus/bus.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"

namespace coopnav::gnss {
class NavigationData;
}

namespace coopnav::cli::swarm {

// The time every process of a run shares. "system": the GPS time of the system clock.
// "sim:START[:RATE[:ANCHOR]]": GPS time START (ns, or "scenario" for the scenario's start
// epoch) at the wall instant ANCHOR (Unix ns, CLOCK_REALTIME; default: when this process
// parsed it), advancing RATE times faster than the wall clock. Processes given the same
// string agree on the simulated time, so a restarted process rejoins the run where it is.
class RunClock {
 public:
  // Throws std::invalid_argument naming what is wrong.
  static RunClock parse(const std::string& spec, std::int64_t scenario_start_gps_ns);
  std::int64_t now_gps_ns() const;
  bool simulated() const { return simulated_; }
  double rate() const { return rate_; }
  std::int64_t start_gps_ns() const { return start_gps_ns_; }
  std::int64_t anchor_unix_ns() const { return anchor_unix_ns_; }
  // The same clock as a --clock argument, with the anchor made explicit.
  std::string spec() const;

 private:
  bool simulated_ = false;
  std::int64_t start_gps_ns_ = 0;
  double rate_ = 1.0;
  std::int64_t anchor_unix_ns_ = 0;
};

std::int64_t unix_now_ns();

struct ServiceOptions {
  std::string vehicle;
  int domain = 0;
  std::string dds = "cyclone";
  std::string dds_config;
  std::string scenario;
  std::string clock = "sim:scenario";
  std::uint64_t seed = 0;           // 0: the scenario's seed
  double duration_s = 0.0;          // 0: the scenario's duration
  std::string log_format = "text";  // text | json (services/log.hpp), set when parsed
};

// Adds --vehicle --domain --dds --dds-config --scenario (alias --config) --clock --seed --duration
// --log-format.
void add_service_options(CLI::App& cmd, ServiceOptions& opt, bool vehicle_required = true);

// Everything a simulated source needs: the scenario, its streams for the run's seed, the clock.
struct SimContext {
  sim::Scenario scenario;
  std::shared_ptr<const gnss::NavigationData> nav;
  sim::SensorStreams streams;
  std::int64_t t0_gps_ns = 0;  // scenario start
  std::uint64_t seed = 0;
  RunClock clock;
  double now_s() const;  // simulated seconds since scenario start (negative before it)
  std::int64_t gps_ns_at(double t_s) const;
};

// Loads the scenario, the navigation file and (when `with_streams`) the streams.
// Throws std::runtime_error / std::invalid_argument with the reason.
SimContext load_sim(const ServiceOptions& opt, bool with_streams);

bus::BusOptions bus_options(const ServiceOptions& opt, const RunClock& clock, const std::string& vehicle);

// The clock a recorded or live source runs on. With --clock given: that clock. Otherwise,
// for a recording (first_stamp_ns set): a clock that starts at the data's first stamp and
// runs at replay_speed data seconds per wall second; replay_speed 0 replays as fast as
// possible, and the run's time is then the stamp last handed over. For a live source
// (no first stamp): the system clock.
class ReplayClock {
 public:
  // Throws std::invalid_argument for a bad --clock.
  ReplayClock(const std::string& clock_spec, bool clock_given, double replay_speed,
              std::optional<std::int64_t> first_stamp_ns);
  bool as_fast_as_possible() const { return as_fast_; }
  const RunClock& run_clock() const { return clock_; }
  std::int64_t now_gps_ns() const { return as_fast_ ? data_ns_->load() : clock_.now_gps_ns(); }
  // As fast as possible: the run's time moves to this stamp (ignored otherwise).
  void handed_over(std::int64_t stamp_ns) const {
    if (as_fast_) data_ns_->store(stamp_ns);
  }
  // bus_options() on this clock; as fast as possible, stamps may run ahead of the wall clock.
  bus::BusOptions bus_options(const ServiceOptions& opt) const;
  // "data (as fast as possible)" or the clock's spec.
  std::string describe() const;

 private:
  RunClock clock_;
  bool as_fast_ = false;
  std::shared_ptr<std::atomic<std::int64_t>> data_ns_;
};

// SIGINT/SIGTERM set this flag; services poll it.
void install_stop_handlers();
bool stop_requested();

// Sleeps for a wall-clock duration, returning early when a stop is requested.
void nap_ms(int ms);

}  // namespace coopnav::cli::swarm
