#include "coopnav/services/monitor/web_station.hpp"

#include <mutex>
#include <stdexcept>

#include "coopnav/services/web/server.hpp"

namespace coopnav::monitor_service {

struct WebStation::Impl {
  mutable std::mutex mutex;  // the feed: the monitor's loop and the server's thread (on open)
  StationFeed feed;
  std::uint64_t messages = 0;
  services::ReasonCounts refused;
  std::string host;
  std::unique_ptr<web::Server> server;  // last: no handler runs after it
};

WebStation::WebStation(WebStationOptions o) : impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(o.root / "index.html", ec))
    throw std::runtime_error("web: no index.html in " + o.root.string() +
                             " (the data folder's web/; COOPNAV_DATA_DIR names another data folder)");
  impl_->feed = StationFeed(o.feed);
  impl_->host = o.host;
  web::ServerOptions so;
  so.host = o.host;
  so.port = o.port;
  so.static_root = o.root;
  so.ws_path = "/ws";
  so.subprotocol = kStationSubprotocol;
  so.max_queued_per_client = o.max_queued_per_client;
  web::Handlers h;
  Impl* s = impl_.get();
  h.on_open = [s](web::ClientId c) {
    std::lock_guard lock(s->mutex);
    s->server->send(c, s->feed.hello());
  };
  auto refuse = [s](web::ClientId c) {
    std::lock_guard lock(s->mutex);
    s->refused.add("station.client_message");
    s->server->send(c, R"({"type":"error","text":"the station takes no requests"})");
  };
  h.on_text = [refuse](web::ClientId c, std::string_view) { refuse(c); };
  h.on_binary = [refuse](web::ClientId c, std::string_view) { refuse(c); };
  impl_->server = std::make_unique<web::Server>(so, h);
}

WebStation::~WebStation() { impl_->server.reset(); }

void WebStation::update(const std::vector<Report>& reports, const MonitorCore& core,
                        std::int64_t now_gps_ns) {
  std::lock_guard lock(impl_->mutex);
  for (std::string& m : impl_->feed.update(reports, core, now_gps_ns)) {
    impl_->server->broadcast(std::move(m));
    ++impl_->messages;
  }
}

std::uint16_t WebStation::port() const { return impl_->server->port(); }

std::string WebStation::url() const { return "http://" + impl_->host + ":" + std::to_string(port()) + "/"; }

services::ReasonCounts WebStation::rejections() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->refused;
}

WebStationStats WebStation::stats() const {
  const web::ServerStats w = impl_->server->stats();
  std::lock_guard lock(impl_->mutex);
  return {w.clients, impl_->messages, w.dropped_slow, w.http_requests};
}

}  // namespace coopnav::monitor_service
