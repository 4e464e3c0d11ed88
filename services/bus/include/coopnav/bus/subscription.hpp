// Subscription<Msg>: receives one Protobuf message type from every vehicle on its
// topic, validates each sample, and reports peers joining and leaving.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/counters.hpp"
#include "coopnav/bus/local_write.hpp"
#include "coopnav/bus/peer_event.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/common.pb.h"

namespace coopnav::bus {

// Envelope fields of a received sample; the views are valid during the handler call.
struct SampleMeta {
  std::string_view vehicle;
  std::string_view subject;
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
};

template <class Msg>
struct Received {
  Msg message;
  std::string vehicle;
  std::string subject;
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
};

using PeerHandler = std::function<void(const PeerEvent&)>;

namespace detail {

enum class DecodeResult {
  accepted,
  unparsable,
  wrong_type,
  unsupported_schema,
  inconsistent_envelope,
  queue_overflow
};

// Implemented by Subscription<Msg>: parses, checks and delivers one payload.
class PayloadSink {
 public:
  virtual DecodeResult deliver(const SampleMeta& meta, const std::uint8_t* payload, std::size_t size) = 0;

 protected:
  ~PayloadSink() = default;
};

// Checks the header of a parsed message against the envelope and the expected type.
DecodeResult check_header(const v1::Header& header, const SampleMeta& meta, std::string_view message_type);

class SubscriptionCore {
 public:
  SubscriptionCore(const Bus& bus, std::string_view topic, std::string_view message_type, PayloadSink& sink,
                   PeerHandler on_peer);
  ~SubscriptionCore();  // deletes the DDS reader first: no callback runs after it returns
  SubscriptionCore(const SubscriptionCore&) = delete;
  SubscriptionCore& operator=(const SubscriptionCore&) = delete;

  const TopicSpec& spec() const;
  const BusState* bus() const;
  TopicCounters counters() const;
  std::vector<std::string> peers() const;  // vehicles currently joined
  std::vector<PeerEvent> take_peer_events();
  bool wait_peer_event(std::chrono::milliseconds timeout);
  std::size_t matched_writers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace detail

template <class Msg>
class Subscription final : private detail::PayloadSink {
 public:
  using Handler = std::function<void(const Msg&, const SampleMeta&)>;

  // With a handler, each accepted message is passed to it on the DDS listener
  // thread. Without one, accepted messages are queued (queue_depth, oldest
  // dropped and counted) for take()/wait(). Peer events go to on_peer when given,
  // else to take_peer_events(). Throws std::invalid_argument for a topic of another type.
  Subscription(const Bus& bus, std::string_view topic, Handler handler = {}, PeerHandler on_peer = {},
               std::size_t queue_depth = 1024)
      : handler_(std::move(handler)),
        queue_depth_(queue_depth),
        message_type_(Msg::descriptor()->full_name()),
        core_(bus, topic, Msg::descriptor()->full_name(), *this, std::move(on_peer)) {}

  std::optional<Received<Msg>> take() {
    std::lock_guard lock(mutex_);
    if (queue_.empty()) return std::nullopt;
    Received<Msg> r = std::move(queue_.front());
    queue_.pop_front();
    return r;
  }
  // Waits until a message is queued or the time-out passes; true when one is.
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return ready_.wait_for(lock, timeout, [&] { return !queue_.empty(); });
  }

  TopicCounters counters() const { return core_.counters(); }
  std::vector<std::string> peers() const { return core_.peers(); }
  std::vector<PeerEvent> take_peer_events() { return core_.take_peer_events(); }
  bool wait_peer_event(std::chrono::milliseconds timeout) { return core_.wait_peer_event(timeout); }
  std::size_t matched_writers() const { return core_.matched_writers(); }
  const TopicSpec& spec() const { return core_.spec(); }

 private:
  detail::DecodeResult deliver(const SampleMeta& meta, const std::uint8_t* payload,
                               std::size_t size) override {
    const Msg* msg = local_message(payload, size);
    if (msg == nullptr) {
      if (size > static_cast<std::size_t>(INT32_MAX) ||
          !scratch_.ParseFromArray(payload, static_cast<int>(size))) {
        return detail::DecodeResult::unparsable;
      }
      msg = &scratch_;
    }
    const detail::DecodeResult r = detail::check_header(msg->header(), meta, message_type_);
    if (r != detail::DecodeResult::accepted) return r;
    if (handler_) {
      handler_(*msg, meta);
      return r;
    }
    // A decoded message moves into the queue; this bus's own one is copied.
    Received<Msg> item{msg == &scratch_ ? std::move(scratch_) : Msg(*msg), std::string(meta.vehicle),
                       std::string(meta.subject), meta.seq, meta.stamp_ns};
    bool overflow = false;
    {
      std::lock_guard lock(mutex_);
      if (queue_.size() >= queue_depth_) {
        queue_.pop_front();
        overflow = true;
      }
      queue_.push_back(std::move(item));
    }
    ready_.notify_all();
    return overflow ? detail::DecodeResult::queue_overflow : r;
  }

  // The message a Publisher of this Bus is writing on this thread, when `payload`
  // is exactly its bytes: decoding them would give the same message.
  const Msg* local_message(const std::uint8_t* payload, std::size_t size) const {
    const detail::LocalWrite* w = detail::current_local_write();
    if (w == nullptr || w->bus != core_.bus() || w->spec != &core_.spec() || w->size != size) return nullptr;
    if (size > 0 && std::memcmp(w->bytes, payload, size) != 0) return nullptr;
    return static_cast<const Msg*>(w->message);  // same topic, hence the same message type
  }

  Handler handler_;
  std::size_t queue_depth_;
  std::string message_type_;
  Msg scratch_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Received<Msg>> queue_;
  detail::SubscriptionCore core_;  // last: its reader is deleted before the members above
};

}  // namespace coopnav::bus
