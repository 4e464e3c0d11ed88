// Evaluator: judges a simulated run, beside the flight services and never inside them. It
// subscribes sim/truth and the chief's nav/state, scores the cooperative filter against the truth
// at each nav/state stamp, and runs the same estimator core without cooperation on the chief's own
// inputs (imu, mag, gnss/raw) for the comparison. `coopnav evaluate` runs it as its own process;
// `coopnav estimator --evaluate` beside the estimator in the same process (a second participant).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/estimator/core.hpp"

namespace coopnav::evaluation {

struct EvaluatorConfig {
  std::string chief;
  std::int64_t rms_from_gps_ns = 0;  // errors count from here (the scenario's rms_from_s)
  // The non-cooperative filter: the chief's estimator configuration with cooperation off;
  // nullopt scores the cooperative filter alone.
  std::optional<estimator_service::CoreConfig> nocoop;
};

// RMS of the errors against the truth at the scored stamps.
struct ErrorSummary {
  Eigen::Vector3d acc_bias_rms_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rms_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d att_rms_deg = Eigen::Vector3d::Zero();  // heading, pitch, roll
  int samples = 0;
};

class Evaluator {
 public:
  Evaluator(bus::Bus& bus, EvaluatorConfig config);
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  void poll(std::int64_t now_gps_ns);
  // At the end of the run: takes what the bus still holds and scores every pending estimate whose
  // truth is there; the rest is counted as unscored.
  void finish(std::int64_t now_gps_ns);
  std::uint64_t unscored() const;  // estimates never scored (no truth within 60 ms, or over the cap)
  // "alignment error against sim/truth ..." once per alignment of the chief's filter.
  std::vector<std::string> take_events();
  ErrorSummary coop() const;
  std::optional<ErrorSummary> nocoop() const;
  // The closing lines: "summary coop ..." and "summary nocoop ...".
  std::vector<std::string> summary_lines() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::evaluation
