// The topic table: every coopnav topic name bound to its message type and QoS class.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace coopnav::bus {

// sensor_stream: best effort, keep last (a late sample is worth less than the next one).
// state: reliable, keep last (every sample counts, only the newest few are kept).
// latched: reliable, transient-local, keep last 1 per instance (late joiners get the last value).
enum class QosClass { sensor_stream, state, latched };

std::string_view to_string(QosClass q);

struct TopicSpec {
  std::string_view name;          // DDS topic name, e.g. "coopnav/imu"
  std::string_view message_type;  // full Protobuf name, e.g. "coopnav.v1.ImuSample"
  QosClass qos;
  std::int32_t history_depth;     // keep-last depth per instance (vehicle, subject)
  std::int64_t deadline_ns;       // maximum gap between samples of one instance, 0: none
  std::int64_t max_age_ns;        // samples stamped older than this are dropped, 0: no limit
  std::size_t max_payload_bytes;  // larger payloads are dropped (and refused on publish)
  std::string_view subject;       // what the subject key holds, "" when unused
};

// Topic names, so that callers do not spell them.
namespace topic {
inline constexpr std::string_view imu = "coopnav/imu";
inline constexpr std::string_view mag = "coopnav/mag";
inline constexpr std::string_view gnss_raw = "coopnav/gnss/raw";
inline constexpr std::string_view gnss_ephemeris = "coopnav/gnss/ephemeris";
inline constexpr std::string_view gnss_fix = "coopnav/gnss/fix";
inline constexpr std::string_view cdgnss_baseline = "coopnav/cdgnss/baseline";
inline constexpr std::string_view vision_los = "coopnav/vision/los";
inline constexpr std::string_view nav_state = "coopnav/nav/state";
inline constexpr std::string_view vehicle_status = "coopnav/vehicle/status";
inline constexpr std::string_view sim_truth = "coopnav/sim/truth";
}  // namespace topic

// Every topic, in a fixed order (the index is stable within one build).
std::span<const TopicSpec> topic_table();

// The entry for `name`; throws std::invalid_argument naming the unknown topic.
const TopicSpec& find_topic(std::string_view name);
std::size_t topic_index(std::string_view name);

// MANUAL_BY_TOPIC liveliness lease of every writer: a writer not heard for this
// long (a killed process) is reported left. Each write asserts it; the bus also
// asserts idle writers every lease / 4.
inline constexpr std::int64_t kLivelinessLeaseNs = 1'000'000'000;

}  // namespace coopnav::bus
