// Where the sensors service's streams come from: the simulator (a scenario: the chief's IMU and
// compass, every vehicle's truth) or a recorded IMU log (imu_log.hpp). The command's
// configuration step; the service (services/sensors) only paces and publishes them.
#pragma once

#include <string>
#include <vector>

#include "coopnav/services/sensors/core.hpp"
#include "swarm.hpp"

namespace coopnav::cli {

struct SimulatedSensors {
  sensors_service::Streams streams;
  swarm::RunClock clock;
  std::int64_t end_gps_ns = 0;
  bool chief = false;
  std::string scenario_name;
  std::uint64_t seed = 0;
};

// Throws std::runtime_error naming what is wrong (unknown vehicle, bad scenario).
SimulatedSensors simulated_sensor_streams(const swarm::ServiceOptions& opt, double truth_rate_hz);

struct LoggedImu {
  sensors_service::Streams streams;
  std::int64_t first_gps_ns = 0, last_gps_ns = 0;
  int gps_week = 0;
  std::string counters_text;  // lines, samples, rejected by reason
  std::string first_rejection;
};

// `path`: an imu-csv file; mounting as roll, pitch, yaw (deg). Throws std::runtime_error.
LoggedImu logged_imu_stream(const std::string& path, int week, const std::vector<double>& mounting_rpy_deg,
                            double time_offset_s);

}  // namespace coopnav::cli
