// WebStation: the web ground station, `coopnav monitor --web [PORT]`. The page (HTML, JS, CSS
// and uPlot, from the data folder's web/) over HTTP, and the StationFeed's JSON messages over a
// WebSocket on /ws (subprotocol coopnav.station.v1), on 127.0.0.1 by default. A client gets the
// hello (last snapshot and history) when it connects, then every message. Sending never blocks
// the caller: a client that reads too slowly is dropped (web/server.hpp) and may connect again.
// The station takes no requests: a client's message is answered with an error message and
// counted under "station.client_message".
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/services/monitor/station.hpp"
#include "coopnav/services/reason_counts.hpp"

namespace coopnav::monitor_service {

inline constexpr const char* kStationSubprotocol = "coopnav.station.v1";

struct WebStationOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;   // 0: a free port
  std::filesystem::path root;  // the page's folder (holds index.html)
  StationConfig feed;
  std::size_t max_queued_per_client = 2048;
};

struct WebStationStats {
  std::uint64_t clients = 0, messages = 0, dropped_slow = 0, http_requests = 0;
};

class WebStation {
 public:
  // Throws std::runtime_error when the folder has no index.html or the port cannot be bound.
  explicit WebStation(WebStationOptions options);
  ~WebStation();
  WebStation(const WebStation&) = delete;
  WebStation& operator=(const WebStation&) = delete;

  // After each poll of the monitor, with its reports, under the node's lock (MonitorNode::inspect).
  void update(const std::vector<Report>& reports, const MonitorCore& core, std::int64_t now_gps_ns);

  std::uint16_t port() const;
  std::string url() const;  // http://HOST:PORT/
  WebStationStats stats() const;
  services::ReasonCounts rejections() const;  // the clients' messages refused, by reason id

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::monitor_service
