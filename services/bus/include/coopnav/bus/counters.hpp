// Per-topic robustness counters of one process's bus.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace coopnav::bus {

// Why a received sample was dropped (each has its own counter).
enum class DropReason {
  unparsable,             // payload is not a valid Protobuf message of the topic's type
  wrong_type,             // header.message_type names another message
  unsupported_schema,     // header.schema is not SCHEMA_VERSION_1
  inconsistent_envelope,  // envelope vehicle/seq/stamp differ from the payload's header
  from_future,            // stamp later than now + BusOptions::max_future_ns
  too_old,                // stamp earlier than now - TopicSpec::max_age_ns
  oversized,              // payload larger than TopicSpec::max_payload_bytes
  queue_overflow,         // subscription queue full: the oldest queued sample was discarded
};
std::string_view to_string(DropReason r);

inline constexpr DropReason kDropReasons[] = {
    DropReason::unparsable,         DropReason::wrong_type,
    DropReason::unsupported_schema, DropReason::inconsistent_envelope,
    DropReason::from_future,        DropReason::too_old,
    DropReason::oversized,          DropReason::queue_overflow};

// The stable reason id the services report a drop under on vehicle/status: "bus.decode_failed"
// for unparsable, "bus.<reason>" for the others.
std::string_view reason_id(DropReason r);

struct TopicCounters {
  std::string topic;
  std::uint64_t published = 0;
  std::uint64_t publish_failed = 0;  // refused (oversized, no stamp) or rejected by DDS
  std::uint64_t accepted = 0;        // received, valid, delivered
  std::uint64_t unparsable = 0;
  std::uint64_t wrong_type = 0;
  std::uint64_t unsupported_schema = 0;
  std::uint64_t inconsistent_envelope = 0;
  std::uint64_t from_future = 0;
  std::uint64_t too_old = 0;
  std::uint64_t oversized = 0;
  std::uint64_t queue_overflow = 0;
  std::uint64_t peers_joined = 0;
  std::uint64_t peers_left = 0;

  std::uint64_t of(DropReason r) const;  // the counter of one reason
  std::uint64_t dropped() const {
    return unparsable + wrong_type + unsupported_schema + inconsistent_envelope + from_future + too_old +
           oversized + queue_overflow;
  }
};

}  // namespace coopnav::bus
