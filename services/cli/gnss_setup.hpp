// What `coopnav gnss` needs beyond the gnss service library: its options, the receiver the raw
// publisher is fed from (a real one through receiver_source.hpp, or the scenario's simulated one in
// gnss_sim_source.cpp, the only part that uses coopnav::sim), the navigation data SPP and the chief's CDGNSS
// share, and the chief's CDGNSS with its log lines. The services (services/gnss) only check, solve and
// publish.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/services/gnss/cdgnss_node.hpp"
#include "coopnav/services/gnss/raw_publisher_node.hpp"
#include "swarm.hpp"

namespace coopnav::cli {

struct GnssOptions {
  swarm::ServiceOptions service;
  bool clock_given = false;
  std::string source = "sim";
  std::string format = "ubx";  // serial and tcp sources
  double replay_speed = 1.0;   // recorded sources: data seconds per wall second; 0: as fast as possible
  bool replay_speed_given = false;
  int week = 0;                // RTCM 3 logs: GPS week of the recording (0: from --clock or the computer)
  std::string systems = "GE";  // real receivers: constellations of SPP and CDGNSS
  std::string assist_nav;      // real receivers: RINEX navigation files known before the first epoch
  int frequencies = 2;         // real receivers: CDGNSS on L1 (1) or L1 + L2 (2)
  double status_period_s = 1.0;
  bool cdgnss = false;
  std::string baseline = "engine";  // engine | measurement
  double pairing_wait_s = 0.4;
  double engine_timeout_s = 2.0;
  bool engine_timeout_given = false;
  int max_deputies = 32;
  bool trace = false;
};

// The chief's CDGNSS (services/gnss) in this process, and its log lines.
struct ChiefSetup {
  gnss::CdgnssOptions engine;
  bool take_ephemerides = false;  // the deputies' gnss/ephemeris complete a real receiver's orbits
  std::int64_t stale_after_ns = 0;
  std::int64_t origin_ns = 0;  // printed times are relative to it
};

class ChiefCdgnss {
 public:
  ChiefCdgnss(bus::Bus& bus, const GnssOptions& go, gnss::NavigationData& nav, const ChiefSetup& setup);
  // The chief's own epochs (the raw publisher's), and what it published of them on gnss/raw.
  void own(const gnss_service::RawPublisherOutput& published);
  void step(std::int64_t now_gps_ns);  // baselines, and the engines created and dropped as log lines
  void print_summary(std::int64_t now_gps_ns);
  const gnss_service::CdgnssCore& core() const { return core_; }
  std::uint64_t baselines() const { return node_.published(); }
  std::string status_line() const { return node_.status_line(); }

 private:
  const GnssOptions& go_;
  std::int64_t origin_ns_;
  gnss_service::CdgnssCore core_;
  gnss_service::CdgnssNode node_;
};

// Where the raw publisher's inputs come from, on the run's clock.
class GnssFeed {
 public:
  virtual ~GnssFeed() = default;
  virtual std::int64_t now_gps_ns() const = 0;
  // Before the first poll: the navigation data known at the start, and the bus for what the
  // source publishes itself (the simulation's measurement-level baselines).
  virtual void start(bus::Bus& bus, gnss_service::RawPublisherCore& core) = 0;
  // Hands the core what is due; false once the source has ended.
  virtual bool pump(gnss_service::RawPublisherCore& core) = 0;
  virtual void after_poll(std::int64_t /*now_gps_ns*/) {}
  virtual void idle() {}  // between two polls (the receiver's poll waits by itself)
  virtual std::vector<std::string> status_messages() const { return {}; }
  virtual std::vector<std::string> started_lines(const gnss_service::RawPublisherNode&) const { return {}; }
  // The closing "VEHICLE done: ..." line.
  virtual std::string summary(const gnss_service::RawPublisherNode& node,
                              const gnss_service::RawPublisherCore& core, const ChiefCdgnss* chief) const = 0;
};

struct GnssSetup {
  std::unique_ptr<gnss::NavigationData> nav;  // SPP's and the chief's engine's
  gnss_service::RawPublisherConfig core;
  gnss_service::RawPublisherNodeOptions node;
  std::optional<ChiefSetup> chief;
  bus::BusOptions bus;
  std::string started;                // the first log line
  std::int64_t linger_ns = 0;         // after the source ended, for data in flight
  std::int64_t status_period_ns = 0;  // wall clock: vehicle/status and a "status" log line; 0: none
  std::unique_ptr<GnssFeed> feed;
};

// A real receiver's (--source other than sim) or the simulated one's. Throws std::runtime_error /
// std::invalid_argument with the reason.
GnssSetup make_gnss_setup(const GnssOptions& go);
// The scenario's simulated receiver (gnss_sim_source.cpp).
GnssSetup make_simulated_gnss_setup(const GnssOptions& go);

// "trace raw|baseline ID EPOCH_MS WALL_NS" (--trace, the latency benchmark).
void print_trace(const char* kind, const std::string& id, std::int64_t t_gps_ns);

}  // namespace coopnav::cli
