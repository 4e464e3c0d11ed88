// FoxgloveServer: the monitor's live view for Foxglove and Lichtblick, a Foxglove WebSocket
// server (subprotocol foxglove.websocket.v1) on 127.0.0.1 by default. It subscribes every
// coopnav topic on the monitor's bus and advertises one channel per (topic, vehicle, subject),
// as the MCAP recordings name them, with protobuf encoding and the message's FileDescriptorSet
// (base64) as schema, plus the standard foxglove.LocationFix and foxglove.FrameTransform made
// from gnss/fix and cdgnss/baseline (record/standard.hpp) for the Map and 3D panels. Clients
// subscribe and unsubscribe by channel; each message goes out as a binary frame
// 0x01 | u32 subscription id | u64 log time (GPS ns) | payload, little-endian.
// Requests that are not understood are answered with a status message and counted under a
// reason id ("foxglove.bad_json", ...). Sending never blocks the bus's threads: a client that
// reads too slowly is dropped (web/server.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "coopnav/bus/bus.hpp"
#include "coopnav/services/reason_counts.hpp"

namespace coopnav::monitor_service {

struct FoxgloveOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8765;  // 0: a free port
  std::size_t max_queued_per_client = 4096;
};

struct FoxgloveStats {
  std::uint64_t channels = 0, clients = 0, frames = 0, dropped_slow = 0;
};

class FoxgloveServer {
 public:
  // Throws std::runtime_error when the port cannot be bound, bus::BusError for an endpoint.
  FoxgloveServer(bus::Bus& bus, FoxgloveOptions options = {});
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  std::uint16_t port() const;
  FoxgloveStats stats() const;
  services::ReasonCounts rejections() const;  // the clients' requests refused, by reason id

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

inline constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

}  // namespace coopnav::monitor_service
