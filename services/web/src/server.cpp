#include "coopnav/services/web/server.hpp"

// Boost 1.74's asio misses an include of <utility> for std::exchange.
#include <utility>
//
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace coopnav::web {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

struct Counters {
  std::atomic<std::uint64_t> clients{0}, sessions{0}, messages_sent{0}, dropped_slow{0}, refused{0},
      http_requests{0}, http_errors{0};
};

using Payload = std::shared_ptr<const std::string>;

// Whether a comma-separated header value offers `token`.
bool offers(std::string_view list, std::string_view token) {
  while (!list.empty()) {
    const auto comma = list.find(',');
    std::string_view item = list.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == token) return true;
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace

std::string_view content_type(std::string_view name) {
  const auto dot = name.rfind('.');
  const std::string_view ext = dot == std::string_view::npos ? std::string_view{} : name.substr(dot + 1);
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json") return "application/json";
  if (ext == "png") return "image/png";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

std::filesystem::path resolve_target(const std::filesystem::path& root, std::string_view target) {
  if (root.empty() || target.empty() || target.front() != '/') return {};
  target = target.substr(0, target.find_first_of("?#"));
  if (target.find('\0') != std::string_view::npos || target.find('\\') != std::string_view::npos) return {};
  std::filesystem::path rel;
  std::string_view rest = target.substr(1);
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    const std::string_view seg = rest.substr(0, slash);
    if (seg == "..") return {};
    if (!seg.empty() && seg != ".") rel /= std::string(seg);
    if (slash == std::string_view::npos) break;
    rest.remove_prefix(slash + 1);
  }
  std::filesystem::path file = root / rel;
  std::error_code ec;
  if (rel.empty() || std::filesystem::is_directory(file, ec)) file /= "index.html";
  return file;
}

class WsSession;

struct Server::Impl {
  ServerOptions options;
  Handlers handlers;
  asio::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::uint16_t port = 0;
  Counters counters;
  ClientId next_id = 1;                                  // on the server's thread only
  std::map<ClientId, std::weak_ptr<WsSession>> clients;  // on the server's thread only
  std::thread thread;

  Impl(ServerOptions o, Handlers h) : options(std::move(o)), handlers(std::move(h)) {}
  void accept();
  void deliver(ClientId id, const Payload& p, bool binary);
};

// One WebSocket client: its queue and the one write in flight.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Server::Impl& server, tcp::socket socket, ClientId id)
      : server_(server), ws_(std::move(socket)), id_(id) {}

  void start(http::request<http::string_body> req, bool with_subprotocol) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(server_.options.max_incoming_bytes);
    const std::string sub = server_.options.subprotocol;
    ws_.set_option(websocket::stream_base::decorator([sub, with_subprotocol](websocket::response_type& res) {
      res.set(http::field::server, "coopnav");
      // Selected only when offered: a client that offered none refuses an answer with one.
      if (with_subprotocol) res.set(http::field::sec_websocket_protocol, sub);
    }));
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void enqueue(const Payload& p, bool binary) {
    if (closed_) return;
    if (queue_.size() >= server_.options.max_queued_per_client) {
      ++server_.counters.dropped_slow;
      drop();
      return;
    }
    queue_.emplace_back(p, binary);
    if (!writing_ && open_) write_next();
  }

  void drop() {
    if (closed_) return;
    closed_ = true;
    queue_.clear();
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

  void close_gracefully() {
    if (closed_ || !open_) return drop();
    closed_ = true;
    queue_.clear();
    ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](beast::error_code) {});
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return finish();
    open_ = true;
    ++server_.counters.sessions;
    if (server_.handlers.on_open) server_.handlers.on_open(id_);
    read();
    if (!queue_.empty() && !writing_) write_next();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->finish();
      const std::string data = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      const bool text = self->ws_.got_text();
      const Handlers& h = self->server_.handlers;
      if (text && h.on_text) h.on_text(self->id_, data);
      if (!text && h.on_binary) h.on_binary(self->id_, data);
      if (!self->closed_) self->read();
    });
  }

  void write_next() {
    if (queue_.empty() || closed_) return;
    writing_ = true;
    ws_.binary(queue_.front().second);
    ws_.async_write(asio::buffer(*queue_.front().first),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) return self->finish();
                      ++self->server_.counters.messages_sent;
                      if (!self->queue_.empty()) self->queue_.pop_front();
                      self->write_next();
                    });
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    closed_ = true;
    queue_.clear();
    server_.clients.erase(id_);
    --server_.counters.clients;
    if (open_ && server_.handlers.on_close) server_.handlers.on_close(id_);
  }

  Server::Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  ClientId id_;
  beast::flat_buffer buffer_;
  std::deque<std::pair<Payload, bool>> queue_;
  bool open_ = false, writing_ = false, closed_ = false, finished_ = false;
};

// One HTTP connection: static files, or the upgrade to a WebSocket session.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(Server::Impl& server, tcp::socket socket) : server_(server), stream_(std::move(socket)) {}

  void read() {
    req_ = {};
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, req_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->close();
      self->handle();
    });
  }

 private:
  void handle() {
    ++server_.counters.http_requests;
    if (websocket::is_upgrade(req_)) return upgrade();
    if (req_.method() != http::verb::get && req_.method() != http::verb::head)
      return error(http::status::method_not_allowed, "only GET and HEAD\n");
    const std::filesystem::path file = resolve_target(
        server_.options.static_root, std::string_view(req_.target().data(), req_.target().size()));
    if (file.empty()) return error(http::status::not_found, "not found\n");
    std::ifstream in(file, std::ios::binary);
    if (!in) return error(http::status::not_found, "not found\n");
    std::string body{std::istreambuf_iterator<char>(in), {}};
    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req_.version());
    res->set(http::field::server, "coopnav");
    res->set(http::field::content_type, std::string(content_type(file.filename().string())));
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(req_.keep_alive());
    const std::size_t size = body.size();
    if (req_.method() != http::verb::head) res->body() = std::move(body);
    res->content_length(size);
    write(res);
  }

  void upgrade() {
    const std::string_view target(req_.target().data(), req_.target().size());
    if (target.substr(0, target.find('?')) != server_.options.ws_path)
      return error(http::status::not_found, "no WebSocket here\n");
    const auto offered = req_[http::field::sec_websocket_protocol];
    const std::string& sub = server_.options.subprotocol;
    const bool has_sub = !sub.empty() && offers(std::string_view(offered.data(), offered.size()), sub);
    if ((!sub.empty() && !has_sub) || server_.clients.size() >= server_.options.max_clients) {
      ++server_.counters.refused;
      return error(http::status::bad_request,
                   has_sub || sub.empty() ? "too many clients\n" : "subprotocol " + sub + " required\n");
    }
    const ClientId id = server_.next_id++;
    auto session = std::make_shared<WsSession>(server_, stream_.release_socket(), id);
    server_.clients.emplace(id, session);
    ++server_.counters.clients;
    session->start(std::move(req_), has_sub);
  }

  void error(http::status status, std::string text) {
    ++server_.counters.http_errors;
    auto res = std::make_shared<http::response<http::string_body>>(status, req_.version());
    res->set(http::field::server, "coopnav");
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->keep_alive(false);
    res->body() = std::move(text);
    res->prepare_payload();
    write(res);
  }

  void write(const std::shared_ptr<http::response<http::string_body>>& res) {
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec || !res->keep_alive()) return self->close();
      self->read();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  Server::Impl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> req_;
};

void Server::Impl::accept() {
  acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (!acceptor.is_open()) return;
    if (!ec) std::make_shared<HttpSession>(*this, std::move(socket))->read();
    accept();
  });
}

void Server::Impl::deliver(ClientId id, const Payload& p, bool binary) {
  const auto it = clients.find(id);
  if (it == clients.end()) return;
  if (const auto s = it->second.lock()) s->enqueue(p, binary);
}

Server::Server(ServerOptions options, Handlers handlers)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(handlers))) {
  Impl& s = *impl_;
  beast::error_code ec;
  const auto address = asio::ip::make_address(s.options.host, ec);
  const std::string where = s.options.host + ":" + std::to_string(s.options.port);
  if (ec) throw std::runtime_error("web: bad address " + s.options.host + ": " + ec.message());
  const tcp::endpoint endpoint(address, s.options.port);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("web: cannot listen on " + where + ": " + ec.message());
  s.port = s.acceptor.local_endpoint().port();
  s.accept();
  s.thread = std::thread([&s] { s.ioc.run(); });
}

Server::~Server() {
  Impl& s = *impl_;
  asio::post(s.ioc, [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
    for (auto& [id, weak] : s.clients)
      if (const auto session = weak.lock()) session->drop();
    // Posted after the aborted operations of the closed sockets: their handlers run first.
    asio::post(s.ioc, [&s] { s.ioc.stop(); });
  });
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t Server::port() const { return impl_->port; }
const ServerOptions& Server::options() const { return impl_->options; }

void Server::send(ClientId client, std::string message, bool binary) {
  auto p = std::make_shared<const std::string>(std::move(message));
  asio::post(impl_->ioc, [s = impl_.get(), client, p, binary] { s->deliver(client, p, binary); });
}

void Server::broadcast(std::string message, bool binary) {
  auto p = std::make_shared<const std::string>(std::move(message));
  asio::post(impl_->ioc, [s = impl_.get(), p, binary] {
    // A copy of the ids: a dropped client leaves the map while we walk it.
    std::vector<ClientId> ids;
    for (const auto& [id, weak] : s->clients) ids.push_back(id);
    for (const ClientId id : ids) s->deliver(id, p, binary);
  });
}

void Server::close(ClientId client) {
  asio::post(impl_->ioc, [s = impl_.get(), client] {
    const auto it = s->clients.find(client);
    if (it == s->clients.end()) return;
    if (const auto session = it->second.lock()) session->close_gracefully();
  });
}

ServerStats Server::stats() const {
  const Counters& c = impl_->counters;
  return {c.clients.load(), c.sessions.load(),      c.messages_sent.load(), c.dropped_slow.load(),
          c.refused.load(), c.http_requests.load(), c.http_errors.load()};
}

}  // namespace coopnav::web
