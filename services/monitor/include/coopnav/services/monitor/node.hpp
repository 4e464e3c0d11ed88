// MonitorNode: the monitor on the bus. Subscribes gnss/fix, cdgnss/baseline, vision/los,
// nav/state, vehicle/status and, when scoring a simulation, sim/truth; decodes each sample into
// the core's typed inputs (at arrival, so that a flood is refused before it can crowd out
// others in a queue) and hands it the peers joining and leaving every topic. Publishes nothing.
// poll() does one round; the command calls it in its loop, a test on the step clock.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/monitor/core.hpp"

namespace coopnav::monitor_service {

struct NodeOptions {
  bool subscribe_truth = false;  // sim/truth (a simulation scored against truth)
};

class MonitorNode {
 public:
  // The core outlives the node. Throws bus::BusError when an endpoint cannot be created.
  MonitorNode(bus::Bus& bus, MonitorCore& core, NodeOptions options = {});
  ~MonitorNode();
  MonitorNode(const MonitorNode&) = delete;
  MonitorNode& operator=(const MonitorNode&) = delete;

  // Steps the core at `now_gps_ns` (status time-outs); returns its reports since the last poll.
  std::vector<Report> poll(std::int64_t now_gps_ns);
  // Runs `f` on the core while no sample can reach it (samples arrive on the bus's threads).
  void inspect(const std::function<void(const MonitorCore&)>& f) const;

  std::vector<std::string> subscribed_topics() const;
  // Refusals of the core (monitor.<reason>, per vehicle summed) and of the bus (bus.<reason>).
  ReasonCounts all_rejections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::monitor_service
