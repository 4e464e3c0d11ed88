// A subscription to one coopnav topic of the table without naming its message type: each
// accepted sample reaches the handler as its serialized payload with its envelope. What the
// recorder and the monitor's Foxglove server share. The handler runs on the bus's threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "coopnav/bus/bus.hpp"

namespace coopnav::record {

struct RawSample {
  std::size_t topic = 0;  // index in bus::topic_table()
  std::string_view vehicle, subject;
  std::uint64_t seq = 0;
  std::int64_t log_ns = 0;      // the subscriber's bus clock at arrival
  std::int64_t publish_ns = 0;  // the sample's source stamp (header.t_gps_ns)
  std::string bytes;            // the message, serialized
};

class RawSubscription {
 public:
  virtual ~RawSubscription() = default;
};

// Throws std::logic_error for a topic whose message type is not linked in, bus::BusError for
// the endpoint.
std::unique_ptr<RawSubscription> subscribe_raw(const bus::Bus& bus, std::size_t topic,
                                               std::function<void(RawSample&&)> on_sample);

}  // namespace coopnav::record
