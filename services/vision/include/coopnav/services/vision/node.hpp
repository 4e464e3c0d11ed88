// The vision service's bus adapter: binds cdgnss/baseline and nav/state to the core, publishes
// vision/los per deputy and the service's vehicle/status (phase, rejections per reason id).
// Single-threaded: the subscriptions only filter and queue (so a flood from another vehicle
// cannot push the chief's samples out); step() hands what is queued to the core on the caller's
// thread, the same way in the command's run loop and in tests on a step clock.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/vision/core.hpp"

namespace coopnav::vision_service {

struct NodeConfig {
  std::string service = "vision";  // vehicle/status subject
  std::string software_version;
  std::int64_t status_period_ns = 1'000'000'000;  // on the bus clock
  std::size_t inbox_depth = 4096;                 // per topic, between two steps
};

class Node {
 public:
  // Inputs from vehicles other than bus.vehicle() are refused (vision.wrong_vehicle).
  Node(const bus::Bus& bus, Core& core, NodeConfig config = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Hands every queued baseline and nav/state to the core and publishes vehicle/status when due.
  void step();
  // step(), then the frame through the core; publishes a vision/los per detection and returns them.
  FrameOutcome process(const FrameInput& frame);
  // Publishes one LOS that did not come from a frame (a simulation's measurement-level LOS).
  bool publish(const LosOutput& los, const std::string& source);
  // vehicle/status now; `stopping` for the last one.
  void publish_status(bool stopping = false);

  const std::map<std::string, std::uint64_t>& published() const;  // LOS per deputy
  Core& core() { return core_; }
  const Core& core() const { return core_; }

 private:
  struct Impl;
  Core& core_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::vision_service
