// Bus: one DDS participant of one vehicle process, on Cyclone DDS or Fast DDS.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "coopnav/bus/counters.hpp"
#include "coopnav/bus/vendor.hpp"

namespace coopnav::bus {

// Thrown when a participant, topic or endpoint cannot be created.
class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BusOptions {
  Vendor vendor = Vendor::cyclone;
  int domain = 0;
  std::string vehicle;      // this vehicle's id (envelope key and header.vehicle)
  std::string config_path;  // vendor XML (--dds-config); empty: the built-in loopback config
  // GPS time now, ns since 1980-01-06; empty: the system clock (UTC + 18 s leap seconds).
  std::function<std::int64_t()> now_gps_ns;
  std::int64_t max_future_ns = 2'000'000'000;  // samples stamped later than now + this are dropped
  // At close, one stderr line per topic that dropped samples (accepted and each reason):
  // the record of what a service rejected, for its log.
  bool report_drops_at_close = false;
};

// The system clock as GPS time (leap seconds as of 2017: 18 s).
std::int64_t system_gps_now_ns();

namespace detail {
struct BusState;
}

class Bus {
 public:
  explicit Bus(BusOptions options);  // throws BusError, std::runtime_error (config file)
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const std::string& vehicle() const;
  Vendor vendor() const;
  int domain() const;
  std::int64_t now_gps_ns() const;

  // One entry per topic of the table, summed over this bus's publishers and subscriptions.
  std::vector<TopicCounters> counters() const;

  // Shared with the endpoints so that the participant outlives them.
  const std::shared_ptr<detail::BusState>& state() const { return state_; }

 private:
  std::shared_ptr<detail::BusState> state_;
};

}  // namespace coopnav::bus
