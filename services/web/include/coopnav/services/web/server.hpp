// An HTTP + WebSocket server on Boost.Beast for the ground station: static files from a folder
// (the binary's data folder) and WebSocket sessions on one path. One thread of its own runs
// every socket; handlers run on it. send() and broadcast() never block the caller (a bus
// thread): they hand the message to the server's thread, which queues it per client. A client
// whose queue is full (it reads slower than messages come) is dropped and counted.
// Bound to 127.0.0.1 unless told otherwise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace coopnav::web {

struct ServerOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;                   // 0: a free port, see Server::port()
  std::filesystem::path static_root;        // files served under "/", empty: none
  std::string ws_path = "/ws";              // where WebSocket upgrades are accepted
  std::string subprotocol;                  // when set, clients must offer it and it is selected
  std::size_t max_queued_per_client = 512;  // messages waiting to be sent to one client
  std::size_t max_clients = 32;
  std::size_t max_incoming_bytes = 1 << 20;  // a larger client message closes the session
};

using ClientId = std::uint64_t;

// Called on the server's thread.
struct Handlers {
  std::function<void(ClientId)> on_open;
  std::function<void(ClientId, std::string_view text)> on_text;
  std::function<void(ClientId, std::string_view bytes)> on_binary;
  std::function<void(ClientId)> on_close;
};

struct ServerStats {
  std::uint64_t clients = 0;   // connected now
  std::uint64_t sessions = 0;  // WebSocket sessions opened since start
  std::uint64_t messages_sent = 0;
  std::uint64_t dropped_slow = 0;  // clients dropped because their queue was full
  std::uint64_t refused = 0;       // upgrades refused (no subprotocol, too many clients)
  std::uint64_t http_requests = 0;
  std::uint64_t http_errors = 0;  // answered 400, 403, 404 or 405
};

class Server {
 public:
  // Binds, listens and starts the server's thread. Throws std::runtime_error naming the
  // address when it cannot bind.
  explicit Server(ServerOptions options, Handlers handlers = {});
  ~Server();  // closes every session and joins the thread
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  const ServerOptions& options() const;

  // Queue a message for one client (ignored when it is gone) or for every client.
  void send(ClientId client, std::string message, bool binary = false);
  void broadcast(std::string message, bool binary = false);
  // Closes one client's session (e.g. a protocol error).
  void close(ClientId client);

  ServerStats stats() const;

  struct Impl;  // opaque (named by the sessions in server.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

// The Content-Type served for a file name ("index.html" -> "text/html; charset=utf-8").
std::string_view content_type(std::string_view file_name);
// The file under `root` that an HTTP target names; empty when the target is not a plain path
// below root ("..", a NUL, a backslash). "/" and folders name their index.html.
std::filesystem::path resolve_target(const std::filesystem::path& root, std::string_view target);

}  // namespace coopnav::web
