// A scenario's simulated sources for the live services: the sensors service's streams (the
// chief's IMU and compass, every vehicle's truth), the chief's measurement-level GNSS epochs and
// each deputy's measurement-level cooperative halves (cdgnss/baseline and vision/los) as bus
// publishers. The simulation's commands (coopnav sensors|gnss|vision --scenario) and the
// in-process swarm of the live == batch test use them; the flight services never link this
// library (tests/wiring/check_services_without_sim.sh).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/sensors/core.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"

namespace coopnav::sim_live {

// The sensors service's streams of `vehicle`: the chief's IMU and compass samples (the deputies'
// sensors are not modelled) and its truth at truth_rate_hz, with the true biases and receiver
// clock for the chief. Stamps are t0_gps_ns + round(t_s * 1e9), as the batch runner's.
// Throws std::invalid_argument for a vehicle not in the scenario or a rate <= 0.
sensors_service::Streams sensor_streams(const sim::Scenario& s, const sim::SensorStreams& streams,
                                        std::int64_t t0_gps_ns, const std::string& vehicle,
                                        double truth_rate_hz);

// GPS time of scenario time t_s.
std::int64_t gps_ns_at(std::int64_t t0_gps_ns, double t_s);

// The chief's measurement-level GNSS epochs on gnss/raw (GPS L1 C/A pseudoranges with the
// scenario's sigma; the estimator forms the satellite states from the scenario's orbits).
class MeasurementLevelGnss {
 public:
  MeasurementLevelGnss(bus::Bus& bus, const sim::Scenario& s, const sim::SensorStreams& streams,
                       std::int64_t t0_gps_ns);
  ~MeasurementLevelGnss();
  MeasurementLevelGnss(const MeasurementLevelGnss&) = delete;
  MeasurementLevelGnss& operator=(const MeasurementLevelGnss&) = delete;
  // Publishes the epochs stamped at or before now_gps_ns (each once); returns how many.
  std::size_t step(std::int64_t now_gps_ns);
  std::uint64_t published() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Each deputy epoch's cooperative halves at measurement level: the baseline with the scenario's
// CDGNSS errors (cdgnss/baseline, fixed) and the camera LOS with its errors (vision/los), published
// `delay_ns` after the epoch (the scenario's latency in the in-process swarm; the services' pairing
// waits in a live run), for the deputies that `present(deputy, t_gps_ns)` admits. The streams hold
// no epoch of a deputy outside the scenario's join_s/leave_s window, so the windows hold here too.
class MeasurementLevelCooperative {
 public:
  using Presence = std::function<bool(const std::string& deputy, std::int64_t t_gps_ns)>;
  struct Options {
    std::int64_t delay_ns = 0;
    bool baselines = true, lines_of_sight = true;
    std::string camera = "cam0";
    Presence present;  // empty: every deputy of the scenario, always
  };
  MeasurementLevelCooperative(bus::Bus& bus, const sim::SensorStreams& streams, std::int64_t t0_gps_ns,
                              Options options);
  ~MeasurementLevelCooperative();
  MeasurementLevelCooperative(const MeasurementLevelCooperative&) = delete;
  MeasurementLevelCooperative& operator=(const MeasurementLevelCooperative&) = delete;
  // Publishes the halves due at now_gps_ns (epoch + delay <= now); returns how many messages.
  std::size_t step(std::int64_t now_gps_ns);
  std::uint64_t baselines() const;
  std::uint64_t lines_of_sight() const;
  std::uint64_t absent() const;  // epochs of deputies that `present` did not admit

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::sim_live
