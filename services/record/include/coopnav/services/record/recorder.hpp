// Recorder: the bus adapter of `coopnav record`. Subscribes coopnav topics (every one of the
// topic table by default) and writes each accepted sample to an McapWriter: one channel per
// (topic, vehicle, subject), named by the topic, with the vehicle and the subject in its
// metadata; the schema is the topic's Protobuf FileDescriptorSet. Log time is the recorder's
// bus clock at arrival, publish time the sample's source stamp (header.t_gps_ns), both GPS ns.
// Beside them the standard Foxglove messages (standard.hpp), on a channel per (topic, vehicle)
// with the same times, so that Foxglove's Map and 3D panels show the recorded flight.
// Samples arrive on the vendor's listener threads and are queued; poll() writes them on the
// caller's thread, so a slow disk never blocks DDS.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/record/mcap_writer.hpp"

namespace coopnav::record {

// Record-to-disk latency: the wall time from a sample's arrival at the recorder to the
// flush() that handed its bytes to the system (what a kill or a power cut cannot take any more).
struct DiskLatency {
  std::uint64_t messages = 0;                       // messages flushed so far
  double p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;  // percentiles to 1 ms; the maximum exact
};

struct RecorderOptions {
  std::vector<std::string> topics;     // empty: every topic of the table
  std::size_t max_queued = 1'000'000;  // samples waiting for poll(); beyond, the oldest is dropped
  bool standard_messages = true;       // also foxglove.LocationFix and FrameTransform (standard.hpp)
};

class Recorder {
 public:
  // Throws std::invalid_argument naming an unknown topic, bus::BusError for an endpoint.
  Recorder(bus::Bus& bus, McapWriter& writer, RecorderOptions options = {});
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Writes what was queued since the last call; returns how many messages. Throws McapError
  // when the file cannot be written.
  std::size_t poll();
  // McapWriter::flush(): the open chunk closed and everything written handed to the system.
  // The latency of every message written since the last flush is counted in disk_latency().
  void flush();
  DiskLatency disk_latency() const;

  std::vector<std::string> topics() const;
  // Messages written per topic (every topic subscribed appears, with 0 when nothing came).
  std::map<std::string, std::uint64_t> written() const;
  std::uint64_t dropped_queue_full() const;
  // The standard Foxglove messages written beside them (record/standard.hpp).
  std::uint64_t standard_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The metadata keys of a recorded channel.
inline constexpr const char* kVehicleKey = "vehicle";
inline constexpr const char* kSubjectKey = "subject";

}  // namespace coopnav::record
