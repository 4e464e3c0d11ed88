#include "coopnav/bus/topics.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace coopnav::bus {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000 * kMs;
constexpr std::size_t kKiB = 1024;

// Deadlines sit above the slowest expected rate of each stream and above the
// liveliness lease, so a killed writer is reported as liveliness_lost, while a
// writer that stays alive but stops sending is reported as data_timeout.
// Latched topics accept old stamps: a late joiner gets the last ephemeris or status.
constexpr std::array kTopics{
    TopicSpec{topic::imu, "coopnav.v1.ImuSample", QosClass::sensor_stream, 64, 2 * kS, 10 * kS, 1 * kKiB, ""},
    TopicSpec{topic::mag, "coopnav.v1.MagSample", QosClass::sensor_stream, 16, 2 * kS, 10 * kS, 1 * kKiB, ""},
    // Reliable: a lost raw epoch is a lost CDGNSS baseline.
    TopicSpec{topic::gnss_raw, "coopnav.v1.GnssRawEpoch", QosClass::state, 16, 3 * kS, 60 * kS, 64 * kKiB,
              ""},
    TopicSpec{topic::gnss_ephemeris, "coopnav.v1.GnssEphemeris", QosClass::latched, 1, 0, 0, 4 * kKiB,
              "satellite and message, e.g. G05, E11/inav, iono/GPS"},
    TopicSpec{topic::gnss_fix, "coopnav.v1.GnssFix", QosClass::state, 4, 3 * kS, 60 * kS, 4 * kKiB, ""},
    TopicSpec{topic::cdgnss_baseline, "coopnav.v1.CdgnssBaseline", QosClass::state, 8, 0, 60 * kS, 4 * kKiB,
              "deputy id"},
    TopicSpec{topic::vision_los, "coopnav.v1.VisionLos", QosClass::state, 8, 0, 60 * kS, 4 * kKiB,
              "deputy id"},
    TopicSpec{topic::nav_state, "coopnav.v1.NavState", QosClass::state, 4, 2 * kS, 60 * kS, 64 * kKiB, ""},
    TopicSpec{topic::vehicle_status, "coopnav.v1.VehicleStatus", QosClass::latched, 1, 0, 0, 64 * kKiB,
              "service name"},
    TopicSpec{topic::sim_truth, "coopnav.v1.SimTruth", QosClass::sensor_stream, 16, 0, 60 * kS, 4 * kKiB, ""},
};

}  // namespace

std::string_view to_string(QosClass q) {
  switch (q) {
    case QosClass::sensor_stream:
      return "sensor_stream";
    case QosClass::state:
      return "state";
    case QosClass::latched:
      return "latched";
  }
  return "?";
}

std::span<const TopicSpec> topic_table() { return kTopics; }

std::size_t topic_index(std::string_view name) {
  for (std::size_t i = 0; i < kTopics.size(); ++i) {
    if (kTopics[i].name == name) return i;
  }
  throw std::invalid_argument("unknown topic '" + std::string(name) + "'");
}

const TopicSpec& find_topic(std::string_view name) { return kTopics[topic_index(name)]; }

}  // namespace coopnav::bus
