// A plain vendor ping-pong: the bus's envelope type, QoS and loopback
// configuration written and read with each vendor's own API and nothing else
// (no Protobuf, no validation, no counters, no peers). The baseline against
// which bench_bus measures what the bus adds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "coopnav/bus/topics.hpp"
#include "coopnav/bus/vendor.hpp"

namespace coopnav::bench {

// Called on the vendor's listener thread with the (loaned) envelope fields.
using PlainSampleHandler = void (*)(void* context, std::string_view vehicle, std::uint64_t seq,
                                    std::int64_t stamp_ns, const std::uint8_t* payload, std::size_t size);

// One participant with one writer and one reader of coopnav::Envelope on `spec.name`,
// with the QoS the bus gives that topic.
class PlainEndpoint {
 public:
  virtual ~PlainEndpoint() = default;
  virtual bool write(const std::string& vehicle, std::uint64_t seq, std::int64_t stamp_ns,
                     const std::uint8_t* payload, std::size_t size) = 0;
  virtual std::size_t matched_readers() const = 0;
  virtual std::size_t matched_writers() const = 0;
};

// `xml`: bus::loopback_config_xml(vendor), the bus's default. Throws std::runtime_error.
std::unique_ptr<PlainEndpoint> make_plain_endpoint(bus::Vendor vendor, int domain, const std::string& xml,
                                                   const bus::TopicSpec& spec, PlainSampleHandler handler,
                                                   void* context);

}  // namespace coopnav::bench
