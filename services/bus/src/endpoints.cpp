// PublisherCore and SubscriptionCore: the vendor-neutral halves of Publisher<Msg>
// and Subscription<Msg> (validation, counters, peers).
#include <algorithm>
#include <array>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>

#include "bus_state.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"

namespace coopnav::bus {

std::string_view to_string(PublishResult r) {
  switch (r) {
    case PublishResult::ok:
      return "ok";
    case PublishResult::missing_stamp:
      return "missing_stamp";
    case PublishResult::oversized:
      return "oversized";
    case PublishResult::dds_error:
      return "dds_error";
  }
  return "?";
}

namespace detail {
namespace {

constexpr std::int64_t kGoodbyeAckTimeoutNs = 200'000'000;

const TopicSpec& checked_topic(std::string_view topic, std::string_view message_type) {
  const TopicSpec& spec = find_topic(topic);
  if (spec.message_type != message_type) {
    throw std::invalid_argument("topic '" + std::string(topic) + "' carries " +
                                std::string(spec.message_type) + ", not " + std::string(message_type));
  }
  return spec;
}

}  // namespace

// ---------------------------------------------------------------- publisher

struct PublisherCore::Impl {
  std::shared_ptr<BusState> bus;
  const TopicSpec* spec;
  AtomicCounters* counters;
  std::unique_ptr<EnvelopeWriter> writer;
  std::string subject;  // NUL-terminated copy for the vendor
};

PublisherCore::PublisherCore(const Bus& bus, std::string_view topic, std::string_view message_type)
    : impl_(std::make_unique<Impl>()) {
  impl_->bus = bus.state();
  impl_->spec = &checked_topic(topic, message_type);
  impl_->counters = &impl_->bus->counters[topic_index(topic)];
  impl_->writer = impl_->bus->participant->create_writer(*impl_->spec);
  impl_->bus->add_writer(impl_->writer.get());
}

PublisherCore::~PublisherCore() {
  impl_->bus->remove_writer(impl_->writer.get());
  // Goodbye, so that readers of every vendor report writer_gone at once.
  static const std::string kNoSubject;
  if (impl_->writer->write(impl_->bus->options.vehicle, kNoSubject, kGoodbyeSeq, impl_->bus->now_gps_ns(),
                           nullptr, 0)) {
    impl_->writer->wait_for_acks(kGoodbyeAckTimeoutNs);
  }
}

const LocalWrite*& current_local_write() {
  thread_local const LocalWrite* current = nullptr;
  return current;
}

const TopicSpec& PublisherCore::spec() const { return *impl_->spec; }
const BusState* PublisherCore::bus() const { return impl_->bus.get(); }
const std::string& PublisherCore::vehicle() const { return impl_->bus->options.vehicle; }
std::size_t PublisherCore::matched_readers() const { return impl_->writer->matched_readers(); }

PublishResult PublisherCore::refuse(PublishResult reason) {
  ++impl_->counters->publish_failed;
  return reason;
}

PublishResult PublisherCore::write(std::string_view subject, std::uint64_t seq, std::int64_t stamp_ns,
                                   const std::uint8_t* payload, std::size_t size) {
  impl_->subject.assign(subject);
  if (!impl_->writer->write(impl_->bus->options.vehicle, impl_->subject, seq, stamp_ns, payload, size)) {
    return refuse(PublishResult::dds_error);
  }
  ++impl_->counters->published;
  return PublishResult::ok;
}

// ---------------------------------------------------------------- subscription

DecodeResult check_header(const v1::Header& header, const SampleMeta& meta, std::string_view message_type) {
  if (header.message_type() != message_type) return DecodeResult::wrong_type;
  if (header.schema() != v1::SCHEMA_VERSION_1) return DecodeResult::unsupported_schema;
  if (header.vehicle() != meta.vehicle || header.seq() != meta.seq || header.t_gps_ns() != meta.stamp_ns) {
    return DecodeResult::inconsistent_envelope;
  }
  return DecodeResult::accepted;
}

struct SubscriptionCore::Impl final : ReaderListener {
  std::shared_ptr<BusState> bus;
  const TopicSpec* spec = nullptr;
  AtomicCounters* bus_counters = nullptr;
  AtomicCounters own;
  PayloadSink* sink = nullptr;
  PeerHandler on_peer;
  std::unique_ptr<EnvelopeReader> reader;

  // Peer bookkeeping. Fast DDS 2.9 has no get_key_value() and never delivers
  // state-only samples, so the handle -> key maps are built from data samples.
  struct Peer {
    bool joined = false;
    std::set<HandleId> writers;
    std::set<HandleId> instances;
    std::set<HandleId> stale;  // instances whose deadline passed since their last sample
  };
  mutable std::mutex mutex;
  std::condition_variable events_cv;
  std::map<std::string, Peer, std::less<>> peers;
  std::map<HandleId, std::string> instance_vehicle;
  std::map<HandleId, std::set<std::string>> writer_vehicles;
  std::vector<PeerEvent> events;

  // The (instance, writer) pairs seen lately whose bookkeeping is complete: their
  // samples skip the map updates. Cleared whenever a writer or a deadline changes a peer.
  struct Known {
    HandleId instance;
    HandleId writer;
    const Peer* peer;
  };
  static constexpr std::size_t kKnownSlots = 8;
  std::array<Known, kKnownSlots> known{};
  std::size_t known_count = 0, known_next = 0;

  bool is_known(const RawSample& s) const {
    for (std::size_t i = 0; i < known_count; ++i) {
      const Known& k = known[i];
      if (k.instance == s.instance && k.writer == s.writer) return k.peer->joined && k.peer->stale.empty();
    }
    return false;
  }
  void remember(const RawSample& s, const Peer& p) {
    known[known_next] = Known{s.instance, s.writer, &p};
    known_next = (known_next + 1) % kKnownSlots;
    known_count = std::min(known_count + 1, kKnownSlots);
  }
  void forget_known() { known_count = known_next = 0; }

  void count(DropReason r, const RawSample& s, std::string_view detail) {
    ++own.of(r);
    ++bus_counters->of(r);
    std::string what(to_string(r));
    bus->log.log(spec->name, what,
                 std::string("from '") + std::string(s.vehicle) + "' seq " + std::to_string(s.seq) + ": " +
                     std::string(detail));
  }

  // Called with the mutex held; the handler runs after it is released.
  void emit(std::vector<PeerEvent>& out, PeerChange change, LeftReason reason, const std::string& vehicle) {
    PeerEvent e{change, reason, vehicle, std::string(spec->name), bus->now_gps_ns()};
    if (change == PeerChange::joined) {
      ++own.peers_joined;
      ++bus_counters->peers_joined;
    } else {
      ++own.peers_left;
      ++bus_counters->peers_left;
    }
    out.push_back(std::move(e));
  }

  void publish_events(std::vector<PeerEvent>& out) {
    if (out.empty()) return;
    if (on_peer) {
      for (const PeerEvent& e : out) on_peer(e);
    } else {
      {
        std::lock_guard lock(mutex);
        events.insert(events.end(), out.begin(), out.end());
      }
      events_cv.notify_all();
    }
  }

  void on_sample(const RawSample& s) override {
    if (s.seq == kGoodbyeSeq && s.size == 0) return on_writer_lost(s.writer, LeftReason::writer_gone);
    if (s.size > spec->max_payload_bytes) {
      return count(DropReason::oversized, s, std::to_string(s.size) + " bytes");
    }
    const std::int64_t now = bus->now_gps_ns();
    if (s.stamp_ns > now + bus->options.max_future_ns) {
      return count(DropReason::from_future, s, std::to_string((s.stamp_ns - now) / 1'000'000) + " ms ahead");
    }
    if (spec->max_age_ns > 0 && s.stamp_ns < now - spec->max_age_ns) {
      // In 64 unsigned bits: a stamp near INT64_MIN would overflow the signed difference.
      const std::uint64_t age_ns = static_cast<std::uint64_t>(now) - static_cast<std::uint64_t>(s.stamp_ns);
      return count(DropReason::too_old, s, std::to_string(age_ns / 1'000'000) + " ms old");
    }
    const SampleMeta meta{s.vehicle, s.subject, s.seq, s.stamp_ns};
    const DecodeResult r = sink->deliver(meta, s.payload, s.size);
    switch (r) {
      case DecodeResult::unparsable:
        return count(DropReason::unparsable, s, "not a " + std::string(spec->message_type));
      case DecodeResult::wrong_type:
        return count(DropReason::wrong_type, s, "expected " + std::string(spec->message_type));
      case DecodeResult::unsupported_schema:
        return count(DropReason::unsupported_schema, s, "schema version");
      case DecodeResult::inconsistent_envelope:
        return count(DropReason::inconsistent_envelope, s, "header differs from envelope");
      case DecodeResult::queue_overflow:
        ++own.queue_overflow;
        ++bus_counters->queue_overflow;
        break;
      case DecodeResult::accepted:
        break;
    }
    ++own.accepted;
    ++bus_counters->accepted;
    std::vector<PeerEvent> out;
    {
      std::lock_guard lock(mutex);
      if (is_known(s)) return;
      auto it = peers.find(s.vehicle);
      if (it == peers.end()) it = peers.emplace(std::string(s.vehicle), Peer{}).first;
      Peer& p = it->second;
      p.writers.insert(s.writer);
      p.instances.insert(s.instance);
      p.stale.erase(s.instance);
      instance_vehicle.try_emplace(s.instance, it->first);
      writer_vehicles[s.writer].insert(it->first);
      if (!p.joined) {
        p.joined = true;
        emit(out, PeerChange::joined, LeftReason::none, it->first);
      }
      remember(s, p);
    }
    publish_events(out);
  }

  void on_writer_lost(const HandleId& writer, LeftReason reason) override {
    std::vector<PeerEvent> out;
    {
      std::lock_guard lock(mutex);
      forget_known();
      auto w = writer_vehicles.find(writer);
      if (w == writer_vehicles.end()) return;
      for (const std::string& vehicle : w->second) {
        Peer& p = peers[vehicle];
        p.writers.erase(writer);
        if (p.writers.empty() && p.joined) {
          p.joined = false;
          emit(out, PeerChange::left, reason, vehicle);
        }
      }
      writer_vehicles.erase(w);
    }
    publish_events(out);
  }

  void on_deadline_missed(const HandleId& instance) override {
    std::vector<PeerEvent> out;
    {
      std::lock_guard lock(mutex);
      forget_known();
      auto v = instance_vehicle.find(instance);
      if (v == instance_vehicle.end()) return;
      Peer& p = peers[v->second];
      p.stale.insert(instance);
      if (p.joined && p.stale.size() >= p.instances.size()) {
        p.joined = false;
        emit(out, PeerChange::left, LeftReason::data_timeout, v->second);
      }
    }
    publish_events(out);
  }
};

SubscriptionCore::SubscriptionCore(const Bus& bus, std::string_view topic, std::string_view message_type,
                                   PayloadSink& sink, PeerHandler on_peer)
    : impl_(std::make_unique<Impl>()) {
  impl_->bus = bus.state();
  impl_->spec = &checked_topic(topic, message_type);
  impl_->bus_counters = &impl_->bus->counters[topic_index(topic)];
  impl_->sink = &sink;
  impl_->on_peer = std::move(on_peer);
  impl_->reader = impl_->bus->participant->create_reader(*impl_->spec, *impl_);
}

SubscriptionCore::~SubscriptionCore() { impl_->reader.reset(); }

const TopicSpec& SubscriptionCore::spec() const { return *impl_->spec; }
const BusState* SubscriptionCore::bus() const { return impl_->bus.get(); }
TopicCounters SubscriptionCore::counters() const { return impl_->own.snapshot(impl_->spec->name); }
std::size_t SubscriptionCore::matched_writers() const { return impl_->reader->matched_writers(); }

std::vector<std::string> SubscriptionCore::peers() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::string> out;
  for (const auto& [vehicle, p] : impl_->peers) {
    if (p.joined) out.push_back(vehicle);
  }
  return out;
}

std::vector<PeerEvent> SubscriptionCore::take_peer_events() {
  std::lock_guard lock(impl_->mutex);
  return std::exchange(impl_->events, {});
}

bool SubscriptionCore::wait_peer_event(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  return impl_->events_cv.wait_for(lock, timeout, [&] { return !impl_->events.empty(); });
}

}  // namespace detail
}  // namespace coopnav::bus
