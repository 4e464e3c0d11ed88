// The web server on 127.0.0.1 with a real client (Beast, synchronous): static files and their
// refusals, WebSocket sessions with the subprotocol, and a client that never reads, which is
// dropped and counted while broadcast() keeps returning.
#include "coopnav/services/web/server.hpp"

#include <gtest/gtest.h>

#include <utility>
//
#include <unistd.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <thread>

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using coopnav::web::Server;
using coopnav::web::ServerOptions;
using namespace std::chrono_literals;

std::filesystem::path make_root() {
  const auto root = std::filesystem::path(::testing::TempDir()) / ("web_root_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root / "vendor");
  std::ofstream(root / "index.html") << "<!doctype html><title>t</title>";
  std::ofstream(root / "vendor" / "lib.js") << "var x = 1;";
  std::ofstream(root.parent_path() / "secret.txt") << "no";
  return root;
}

http::response<http::string_body> get(std::uint16_t port, const std::string& target) {
  asio::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1");
  http::write(socket, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(socket, buffer, res);
  return res;
}

// Polls `f` until true or the deadline (the machine may be loaded).
template <class F>
bool eventually(F f, std::chrono::seconds deadline = 20s) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}

TEST(WebServer, ResolvesTargetsBelowTheRootOnly) {
  using coopnav::web::resolve_target;
  const auto root = make_root();
  EXPECT_EQ(resolve_target(root, "/"), root / "index.html");
  EXPECT_EQ(resolve_target(root, "/vendor/lib.js?v=2"), root / "vendor" / "lib.js");
  EXPECT_EQ(resolve_target(root, "/vendor/"), root / "vendor" / "index.html");
  EXPECT_TRUE(resolve_target(root, "/../secret.txt").empty());
  EXPECT_TRUE(resolve_target(root, "/vendor/../../secret.txt").empty());
  EXPECT_TRUE(resolve_target(root, "relative").empty());
  EXPECT_TRUE(resolve_target(root, "/a\\b").empty());
  EXPECT_TRUE(resolve_target({}, "/index.html").empty());
  EXPECT_EQ(coopnav::web::content_type("a.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(coopnav::web::content_type("noext"), "application/octet-stream");
}

TEST(WebServer, ServesStaticFilesAndRefusesTheRest) {
  ServerOptions o;
  o.static_root = make_root();
  Server server(o);
  ASSERT_NE(server.port(), 0);
  const auto index = get(server.port(), "/");
  EXPECT_EQ(index.result(), http::status::ok);
  EXPECT_EQ(index.body(), "<!doctype html><title>t</title>");
  EXPECT_EQ(index[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(get(server.port(), "/vendor/lib.js").body(), "var x = 1;");
  EXPECT_EQ(get(server.port(), "/missing.js").result(), http::status::not_found);
  EXPECT_EQ(get(server.port(), "/../secret.txt").result(), http::status::not_found);
  EXPECT_EQ(server.stats().http_requests, 4u);
  EXPECT_EQ(server.stats().http_errors, 2u);
}

TEST(WebServer, BindsLoopbackByDefaultAndReportsABusyPort) {
  Server a(ServerOptions{});
  EXPECT_EQ(a.options().host, "127.0.0.1");
  ServerOptions same;
  same.port = a.port();
  try {
    Server b(same);
    ADD_FAILURE() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(a.port())),
              std::string::npos)
        << e.what();
  }
}

struct Events {
  std::mutex m;
  std::vector<std::string> texts;
  std::atomic<int> opened{0}, closed{0};
};

websocket::stream<tcp::socket> connect_ws(asio::io_context& ioc, std::uint16_t port, const std::string& sub) {
  websocket::stream<tcp::socket> ws(ioc);
  ws.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  ws.set_option(websocket::stream_base::decorator([sub](websocket::request_type& req) {
    if (!sub.empty()) req.set(http::field::sec_websocket_protocol, sub);
  }));
  websocket::response_type res;
  ws.handshake(res, "127.0.0.1", "/ws");
  if (!sub.empty()) {
    EXPECT_EQ(res[http::field::sec_websocket_protocol], "foxglove.websocket.v1");
  }
  return ws;
}

TEST(WebServer, WebSocketSessionsWithTheSubprotocol) {
  Events ev;
  ServerOptions o;
  o.subprotocol = "foxglove.websocket.v1";
  coopnav::web::Handlers h;
  Server* self = nullptr;
  h.on_open = [&](coopnav::web::ClientId id) {
    ++ev.opened;
    self->send(id, "hello " + std::to_string(id));
  };
  h.on_text = [&](coopnav::web::ClientId, std::string_view t) {
    std::lock_guard l(ev.m);
    ev.texts.emplace_back(t);
  };
  h.on_close = [&](coopnav::web::ClientId) { ++ev.closed; };
  Server server(o, h);
  self = &server;

  asio::io_context ioc;
  auto ws = connect_ws(ioc, server.port(), "other, foxglove.websocket.v1");  // the server picks its own
  beast::flat_buffer buffer;
  ws.read(buffer);
  EXPECT_TRUE(ws.got_text());
  EXPECT_EQ(beast::buffers_to_string(buffer.data()), "hello 1");
  buffer.consume(buffer.size());
  ws.write(asio::buffer(std::string(R"({"op":"subscribe"})")));
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(ev.m);
    return ev.texts.size() == 1;
  }));
  EXPECT_EQ(ev.texts[0], R"({"op":"subscribe"})");
  server.broadcast(std::string("\x01\x02\x00\x03", 4), true);
  ws.read(buffer);
  EXPECT_TRUE(ws.got_binary());
  EXPECT_EQ(beast::buffers_to_string(buffer.data()), std::string("\x01\x02\x00\x03", 4));
  EXPECT_EQ(server.stats().clients, 1u);
  ws.close(websocket::close_code::normal);
  ASSERT_TRUE(eventually([&] { return ev.closed == 1; }));
  EXPECT_EQ(server.stats().clients, 0u);

  // A client that offers no subprotocol is refused and counted.
  asio::io_context ioc2;
  EXPECT_THROW(connect_ws(ioc2, server.port(), ""), boost::system::system_error);
  EXPECT_EQ(server.stats().refused, 1u);
}

TEST(WebServer, ASlowClientIsDroppedAndBroadcastNeverBlocks) {
  ServerOptions o;
  o.max_queued_per_client = 8;
  Server server(o);
  asio::io_context ioc;
  auto slow = connect_ws(ioc, server.port(), "");  // never reads
  auto fast = connect_ws(ioc, server.port(), "");
  ASSERT_TRUE(eventually([&] { return server.stats().sessions == 2; }));
  const std::string big(64 * 1024, 'x');
  // Far more than the socket buffers hold: the slow client's queue fills up.
  for (int i = 0; i < 400 && server.stats().dropped_slow == 0; ++i) {
    server.send(1, big);
    if (i % 50 == 0) std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(eventually([&] { return server.stats().dropped_slow == 1; })) << server.stats().messages_sent;
  EXPECT_TRUE(eventually([&] { return server.stats().clients == 1; }));
  // The other client still gets what is broadcast.
  server.broadcast("still here");
  beast::flat_buffer buffer;
  fast.read(buffer);
  EXPECT_EQ(beast::buffers_to_string(buffer.data()), "still here");
  // The dropped one reads what its socket held, then the end of the stream.
  beast::error_code ec;
  for (int i = 0; i < 1000 && !ec; ++i) {
    beast::flat_buffer b;
    slow.read(b, ec);
  }
  EXPECT_TRUE(ec);
}

}  // namespace
