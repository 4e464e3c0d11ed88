// RawPublisherNode: one vehicle's GNSS receiver on the bus. Publishes what its RawPublisherCore
// makes: gnss/raw (the epochs), gnss/fix (SPP with its covariance), gnss/ephemeris (latched,
// subject per satellite and message, "iono/GPS" for ionosphere/UTC) and the service's phase and
// rejections on vehicle/status (subject "gnss"). The core's inputs come from the command's source
// (a real receiver or the simulator); the node only encodes and publishes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/gnss/raw_publisher_core.hpp"

namespace coopnav::gnss_service {

struct RawPublisherNodeOptions {
  std::string software_version = "0";
  std::string source = "receiver";  // header.source of gnss/raw, gnss/fix and the receiver's ephemerides
  std::string receiver_model;       // gnss/raw receiver_model
  std::string fix_solver = "rtklib-pntpos";
  double pseudorange_sigma_m = 0.0;  // reported on every gnss/raw signal; 0: not reported
  bool chief = false;                // vehicle/status role
  // vehicle/status at most this often on the run clock (and at every phase change); 0: only at
  // phase changes and publish_status().
  double status_interval_s = 1.0;
  std::function<std::vector<std::string>()> status_messages;  // first messages of vehicle/status
};

class RawPublisherNode {
 public:
  // The core outlives the node. Throws bus::BusError when an endpoint cannot be created.
  RawPublisherNode(bus::Bus& bus, RawPublisherCore& core, RawPublisherNodeOptions options = {});
  ~RawPublisherNode();
  RawPublisherNode(const RawPublisherNode&) = delete;
  RawPublisherNode& operator=(const RawPublisherNode&) = delete;

  // Steps the core at `now_gps_ns`, publishes its outputs and, when due, vehicle/status. Returns
  // what the bus took (and every own epoch, which is not published).
  const RawPublisherOutput& poll(std::int64_t now_gps_ns);
  void publish_status(std::int64_t now_gps_ns, bool stopping = false);

  std::uint64_t raw_published() const;
  std::uint64_t fixes_published() const;
  std::uint64_t ephemerides_published(EphemerisOut::Kind kind) const;
  // The core's reasons and what the bus dropped on this node's topics (bus.<reason>).
  ReasonCounts all_rejections() const;
  // "published: N raw epochs, N fixes (N epochs without SPP), N ephemerides".
  std::string status_line() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss_service
