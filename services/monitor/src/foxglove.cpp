#include "coopnav/services/monitor/foxglove.hpp"

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <tuple>
#include <vector>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/record/raw_subscription.hpp"
#include "coopnav/services/record/schemas.hpp"
#include "coopnav/services/record/standard.hpp"
#include "coopnav/services/web/server.hpp"

namespace coopnav::monitor_service {
namespace {

using json = nlohmann::json;

std::string base64(std::string_view in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 | static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out.push_back(kAlphabet[(v >> s) & 63]);
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

void put_le(std::string& s, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

json status_message(int level, const std::string& text) {
  return {{"op", "status"}, {"level", level}, {"message", text}};
}

}  // namespace

struct FoxgloveServer::Impl {
  struct Channel {
    std::uint32_t id = 0;
    json advert;
  };
  using Key = std::tuple<std::string, std::string, std::string>;  // topic, vehicle, subject

  mutable std::mutex mutex;  // the bus's threads and the server's thread
  std::map<Key, Channel> channels;
  std::map<std::string, std::string, std::less<>> schema_of_type;  // base64 FileDescriptorSet
  // Per open client: subscription id -> channel id.
  std::map<web::ClientId, std::map<std::uint32_t, std::uint32_t>> subscriptions;
  std::uint32_t next_channel = 1;
  std::uint64_t frames = 0;
  services::ReasonCounts refused;
  std::unique_ptr<web::Server> server;
  std::vector<std::unique_ptr<record::RawSubscription>> subs;  // last: no sample after them

  Impl(bus::Bus& bus, const FoxgloveOptions& o) {
    web::ServerOptions so;
    so.host = o.host;
    so.port = o.port;
    so.ws_path = "/";  // Foxglove connects to ws://HOST:PORT
    so.subprotocol = kFoxgloveSubprotocol;
    so.max_queued_per_client = o.max_queued_per_client;
    web::Handlers h;
    h.on_open = [this](web::ClientId c) { open(c); };
    h.on_text = [this](web::ClientId c, std::string_view t) { request(c, t); };
    h.on_binary = [this](web::ClientId c, std::string_view) {
      std::lock_guard lock(mutex);
      refused.add("foxglove.unsupported_binary");
      server->send(c, status_message(2, "client binary messages are not supported").dump());
    };
    h.on_close = [this](web::ClientId c) {
      std::lock_guard lock(mutex);
      subscriptions.erase(c);
    };
    server = std::make_unique<web::Server>(so, h);
    for (std::size_t t = 0; t < bus::topic_table().size(); ++t)
      subs.push_back(record::subscribe_raw(bus, t, [this](record::RawSample&& s) { sample(s); }));
  }

  const std::string& schema(std::string_view type) {
    auto it = schema_of_type.find(type);
    if (it == schema_of_type.end())
      it = schema_of_type.emplace(std::string(type), base64(record::file_descriptor_set(type))).first;
    return it->second;
  }

  // The channel of (topic, vehicle, subject), advertised to every client when new. Locked.
  std::uint32_t channel(const std::string& topic, std::string_view type, std::string_view vehicle,
                        std::string_view subject) {
    Key key{topic, std::string(vehicle), std::string(subject)};
    if (const auto it = channels.find(key); it != channels.end()) return it->second.id;
    Channel c;
    c.id = next_channel++;
    c.advert = {{"id", c.id},
                {"topic", topic},
                {"encoding", "protobuf"},
                {"schemaName", type},
                {"schema", schema(type)},
                {"schemaEncoding", "protobuf"},
                {"metadata", {{"vehicle", vehicle}, {"subject", subject}}}};
    // To the clients that have their serverInfo; the others get it with every channel on open.
    const std::string advert = json{{"op", "advertise"}, {"channels", json::array({c.advert})}}.dump();
    for (const auto& [client, subs_of] : subscriptions) server->send(client, advert);
    return channels.emplace(std::move(key), std::move(c)).first->second.id;
  }

  void deliver(std::uint32_t channel_id, std::int64_t log_ns, std::string_view payload) {
    for (const auto& [client, subs_of] : subscriptions) {
      for (const auto& [sub, ch] : subs_of) {
        if (ch != channel_id) continue;
        std::string frame;
        frame.reserve(13 + payload.size());
        frame.push_back(0x01);
        put_le(frame, sub, 4);
        put_le(frame, static_cast<std::uint64_t>(log_ns), 8);
        frame.append(payload);
        server->send(client, std::move(frame), true);
        ++frames;
      }
    }
  }

  void sample(const record::RawSample& s) {
    const bus::TopicSpec& spec = bus::topic_table()[s.topic];
    std::lock_guard lock(mutex);
    deliver(channel(std::string(spec.name), spec.message_type, s.vehicle, s.subject), s.log_ns, s.bytes);
    for (const record::StandardMessage& m : record::standard_messages(spec.name, s.bytes))
      deliver(channel(m.topic, m.type, s.vehicle, ""), s.log_ns, m.bytes);
  }

  void open(web::ClientId c) {
    std::lock_guard lock(mutex);
    subscriptions[c];
    server->send(c, json{{"op", "serverInfo"},
                         {"name", "coopnav monitor"},
                         {"capabilities", json::array()},
                         {"supportedEncodings", json::array()},
                         {"metadata", json::object()},
                         {"sessionId", std::to_string(c)}}
                        .dump());
    json adverts = json::array();
    for (const auto& [key, ch] : channels) adverts.push_back(ch.advert);
    if (!adverts.empty()) server->send(c, json{{"op", "advertise"}, {"channels", adverts}}.dump());
  }

  void refuse(web::ClientId c, std::string_view reason, const std::string& text) {
    refused.add(reason);
    server->send(c, status_message(2, text).dump());
  }

  void request(web::ClientId c, std::string_view text) {
    const json j = json::parse(text, nullptr, false);
    std::lock_guard lock(mutex);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
      return refuse(c, "foxglove.bad_json", "not a JSON object with an op");
    const std::string op = j["op"];
    const auto open_client = subscriptions.find(c);
    if (open_client == subscriptions.end()) return;  // closed meanwhile
    auto& mine = open_client->second;
    if (op == "subscribe") {
      if (!j.contains("subscriptions") || !j["subscriptions"].is_array())
        return refuse(c, "foxglove.bad_request", "subscribe without subscriptions");
      for (const json& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
            !s["id"].is_number_unsigned() || !s["channelId"].is_number_unsigned()) {
          refuse(c, "foxglove.bad_request", "a subscription needs id and channelId");
          continue;
        }
        const std::uint32_t ch = s["channelId"];
        bool known = false;
        for (const auto& [key, channel] : channels) known = known || channel.id == ch;
        if (!known) {
          refuse(c, "foxglove.unknown_channel", "no channel " + std::to_string(ch));
          continue;
        }
        mine[s["id"].get<std::uint32_t>()] = ch;
      }
    } else if (op == "unsubscribe") {
      if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array())
        return refuse(c, "foxglove.bad_request", "unsubscribe without subscriptionIds");
      for (const json& id : j["subscriptionIds"])
        if (id.is_number_unsigned()) mine.erase(id.get<std::uint32_t>());
    } else {
      refuse(c, "foxglove.unsupported_op", "op " + op + " is not supported");
    }
  }
};

FoxgloveServer::FoxgloveServer(bus::Bus& bus, FoxgloveOptions options)
    : impl_(std::make_unique<Impl>(bus, options)) {}

FoxgloveServer::~FoxgloveServer() {
  impl_->subs.clear();  // no sample after this
  impl_->server.reset();
}

std::uint16_t FoxgloveServer::port() const { return impl_->server->port(); }

FoxgloveStats FoxgloveServer::stats() const {
  const web::ServerStats w = impl_->server->stats();
  std::lock_guard lock(impl_->mutex);
  return {impl_->channels.size(), w.clients, impl_->frames, w.dropped_slow};
}

services::ReasonCounts FoxgloveServer::rejections() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->refused;
}

}  // namespace coopnav::monitor_service
