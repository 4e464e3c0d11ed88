// CdgnssNode: the chief's CDGNSS on the bus. Subscribes every vehicle's gnss/raw (and, with a
// real receiver, the deputies' gnss/ephemeris), decodes and checks each message into the core's
// typed inputs, publishes the core's baselines on cdgnss/baseline (subject: the deputy) and its
// phase and rejections on vehicle/status (subject "cdgnss"). Subscriptions only queue; poll()
// drains them on the caller's thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/gnss/cdgnss_core.hpp"

namespace coopnav::gnss_service {

struct CdgnssNodeOptions {
  std::string software_version = "0";
  bool take_ephemerides = false;   // merge the deputies' gnss/ephemeris into the navigation data
  double status_interval_s = 1.0;  // vehicle/status at most this often (and at every phase change)
  bool publish_status = true;
};

class CdgnssNode {
 public:
  // The core outlives the node. Throws bus::BusError when an endpoint cannot be created.
  CdgnssNode(bus::Bus& bus, CdgnssCore& core, CdgnssNodeOptions options = {});
  ~CdgnssNode();
  CdgnssNode(const CdgnssNode&) = delete;
  CdgnssNode& operator=(const CdgnssNode&) = delete;

  // The chief's own epoch, from its receiver in this process.
  void own_epoch(const gnss::ObservationEpoch& e);
  // A gnss/raw epoch this process publishes under the chief's id (stamp and satellite count):
  // its echo on the bus is not taken for another participant claiming the chief's id. The bus
  // names no writer, so an impostor's epoch with the same stamp and count passes as the echo
  // (and is skipped all the same: nothing under the chief's id reaches the engine).
  void own_published(std::int64_t t_gps_ns, std::size_t satellites);

  // Hands the core what the bus queued, steps it at `now_gps_ns`, publishes its baselines and,
  // when due, vehicle/status. Returns the baselines published.
  const std::vector<NamedBaseline>& poll(std::int64_t now_gps_ns);
  void publish_status(std::int64_t now_gps_ns, bool stopping = false);

  std::uint64_t published() const;
  // The core's reasons and what the bus dropped on this node's topics (bus.<reason>).
  ReasonCounts all_rejections() const;
  // "cdgnss: N deputies, ..." for the command's status line.
  std::string status_line() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss_service
