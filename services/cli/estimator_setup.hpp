// The estimator command's options and what they configure: a scenario (simulation) or a vehicle
// file (a real vehicle) into the estimator service's CoreConfig, the run clock and the span of
// the run. The filter configuration itself comes from sim::filter_config (a scenario, as the
// batch runner takes it) or the vehicle file (vehicle_config.hpp): one path each, no other.
#pragma once

#include <CLI/App.hpp>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/services/estimator/core.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/services/evaluate/evaluator.hpp"
#include "coopnav/services/trajectory.hpp"
#include "coopnav/v1/nav_state.pb.h"
#include "swarm.hpp"

namespace coopnav::cli {

struct EstimatorOptions {
  swarm::ServiceOptions service;
  std::string vehicle_config;  // a real vehicle's configuration instead of a scenario
  std::string trajectory;      // every nav/state published, as csv, tum or pos
  std::string trajectory_format = "auto";
  std::string replay;          // an MCAP recording to rerun the filter on, without DDS
  std::string replay_out;      // the replay's nav/state as MCAP
  std::string align = "auto";  // auto: truth with a scenario, sensors with a vehicle file
  bool evaluate = false;       // score against sim/truth beside the estimator (a scenario run)
  bool compare = true;         // the evaluation includes the non-cooperative filter
  bool trace = false;
  double rate_hz = 2.0, deputy_window_s = 1.0;
  estimator_service::AlignmentOptions alignment;
};

void add_estimator_options(CLI::App& cmd, EstimatorOptions& opt);

// --replay: the filter on a recording's raw data (estimator_replay.cpp). Returns the exit status.
int run_estimator_replay(const EstimatorOptions& opt);

struct EstimatorSetup {
  estimator_service::CoreConfig core;
  swarm::RunClock clock;
  std::string description;  // what it runs on, for the first log line
  bool vehicle_file = false;
  std::int64_t t0_gps_ns = 0;  // printed times count from here; 0: the first imu stamp
  std::int64_t end_gps_ns = std::numeric_limits<std::int64_t>::max();
  std::optional<evaluation::EvaluatorConfig> evaluation;  // a scenario run's, when --evaluate
};

// Throws std::runtime_error / std::invalid_argument with the reason (exit status 2).
EstimatorSetup make_estimator_setup(const EstimatorOptions& opt);

// --trajectory: one record per published nav/state, appended (a restart continues the file),
// synced every second; write failures logged and counted on vehicle/status
// (estimator.trajectory_write_failed, estimator.trajectory_dropped), the service going on.
class TrajectoryOutput {
 public:
  explicit TrajectoryOutput(const EstimatorOptions& opt);  // throws std::runtime_error
  // Writes `published`, retries and syncs what waits, and reports the file's faults to `node`.
  void write(estimator_service::EstimatorNode& node, const std::vector<v1::NavState>& published);

 private:
  std::unique_ptr<services::TrajectoryWriter> writer_;
};

}  // namespace coopnav::cli
