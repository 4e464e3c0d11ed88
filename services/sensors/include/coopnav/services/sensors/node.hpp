// SensorsNode: the sensors service on the bus. Publishes what the core hands out on coopnav/imu,
// coopnav/mag and coopnav/sim/truth, and the service's phase and counters on vehicle/status
// (subject "sensors"). A real IMU driver would replace this process and publish the same topics.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/sensors/core.hpp"

namespace coopnav::sensors_service {

struct NodeOptions {
  std::string software_version = "0";
  std::string imu_source = "sim-imu", mag_source = "sim-mag";  // header.source of the samples
  std::vector<std::string> status_messages;                    // e.g. the source and its counters
  std::string truth_scenario;                                  // sim/truth's scenario name and seed
  std::uint64_t truth_seed = 0;
  double status_interval_s = 1.0;
};

class SensorsNode {
 public:
  SensorsNode(bus::Bus& bus, SensorsCore& core, NodeOptions options = {});
  ~SensorsNode();
  SensorsNode(const SensorsNode&) = delete;
  SensorsNode& operator=(const SensorsNode&) = delete;

  // Publishes the samples due at `now_gps_ns` and, when due, vehicle/status. Returns how many
  // samples were published.
  std::size_t poll(std::int64_t now_gps_ns);
  // vehicle/status now (e.g. stopping at the end).
  void publish_status(std::int64_t now_gps_ns, bool stopping = false);
  std::uint64_t published() const;
  std::uint64_t refused_by_bus() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::sensors_service
