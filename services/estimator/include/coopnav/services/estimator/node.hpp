// EstimatorNode: the estimator service on the bus. Subscribes the chief's imu, mag, gnss/raw,
// gnss/fix (alignment from sensors), gnss/ephemeris (a receiver's pseudoranges), cdgnss/baseline
// and vision/los; decodes and checks each message into the core's typed inputs; publishes the
// core's outputs as nav/state and its phase and rejections as vehicle/status (subject
// "estimator"). No sim/ topic: truth scoring is the evaluator's (services/evaluate).
// poll() does one round; the command calls it in its loop, a test on the step clock.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/estimator/core.hpp"
#include "coopnav/v1/nav_state.pb.h"

namespace coopnav::estimator_service {

struct NodeOptions {
  std::string software_version = "0";
  double status_interval_s = 1.0;  // vehicle/status at most this often (and at every phase change)
  // false: a silent node (the evaluator's non-cooperative filter) that publishes nothing; poll()
  // still returns what it would have published.
  bool publish = true;
};

class EstimatorNode {
 public:
  // The core outlives the node. Throws bus::BusError when an endpoint cannot be created.
  EstimatorNode(bus::Bus& bus, EstimatorCore& core, NodeOptions options = {});
  ~EstimatorNode();
  EstimatorNode(const EstimatorNode&) = delete;
  EstimatorNode& operator=(const EstimatorNode&) = delete;

  // Hands the core what the bus queued, steps it at `now_gps_ns`, publishes its nav/state
  // outputs and, when due, vehicle/status. Returns the nav/state messages published.
  const std::vector<v1::NavState>& poll(std::int64_t now_gps_ns);

  // The topics this node subscribes (a test checks that none is a sim/ topic).
  std::vector<std::string> subscribed_topics() const;
  std::uint64_t published() const;
  // Reasons of everything refused: the core's, the filter's and the bus's (bus.<reason>), and
  // the faults of what the command writes beside the bus (set_output_faults).
  ReasonCounts all_rejections() const;
  // Faults of an output the command writes (its trajectory file): counted on vehicle/status under
  // their reason ids, `message` among its messages while not empty, the state degraded while
  // `failing`. Replaces what was set before.
  void set_output_faults(const ReasonCounts& faults, std::string message, bool failing);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// nav/state from a core output (the filter's source counters added by the node).
void to_message(const NavOutput& o, v1::NavState& out);

}  // namespace coopnav::estimator_service
