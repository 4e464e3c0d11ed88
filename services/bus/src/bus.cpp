#include "coopnav/bus/bus.hpp"

#include <chrono>
#include <cstdio>
#include <string>
#include <utility>

#include "bus_state.hpp"
#include "coopnav/bus/topics.hpp"

namespace coopnav::bus {

std::int64_t system_gps_now_ns() {
  // GPS epoch 1980-01-06 is 315964800 s after the Unix epoch; GPS is ahead of UTC by 18 s since 2017.
  constexpr std::int64_t kGpsEpochUnixNs = 315'964'800LL * 1'000'000'000LL;
  constexpr std::int64_t kLeapNs = 18LL * 1'000'000'000LL;
  const auto unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  return static_cast<std::int64_t>(unix_ns) - kGpsEpochUnixNs + kLeapNs;
}

std::string_view to_string(DropReason r) {
  switch (r) {
    case DropReason::unparsable:
      return "unparsable";
    case DropReason::wrong_type:
      return "wrong_type";
    case DropReason::unsupported_schema:
      return "unsupported_schema";
    case DropReason::inconsistent_envelope:
      return "inconsistent_envelope";
    case DropReason::from_future:
      return "from_future";
    case DropReason::too_old:
      return "too_old";
    case DropReason::oversized:
      return "oversized";
    case DropReason::queue_overflow:
      return "queue_overflow";
  }
  return "?";
}

std::string_view reason_id(DropReason r) {
  switch (r) {
    case DropReason::unparsable:
      return "bus.decode_failed";
    case DropReason::wrong_type:
      return "bus.wrong_type";
    case DropReason::unsupported_schema:
      return "bus.unsupported_schema";
    case DropReason::inconsistent_envelope:
      return "bus.inconsistent_envelope";
    case DropReason::from_future:
      return "bus.from_future";
    case DropReason::too_old:
      return "bus.too_old";
    case DropReason::oversized:
      return "bus.oversized";
    case DropReason::queue_overflow:
      return "bus.queue_overflow";
  }
  return "bus.unknown";
}

namespace {
// The counter of one reason, in TopicCounters and in detail::AtomicCounters alike (one list of
// members for both).
template <class Counters>
auto& counter_of(Counters& c, DropReason r) {
  switch (r) {
    case DropReason::unparsable:
      return c.unparsable;
    case DropReason::wrong_type:
      return c.wrong_type;
    case DropReason::unsupported_schema:
      return c.unsupported_schema;
    case DropReason::inconsistent_envelope:
      return c.inconsistent_envelope;
    case DropReason::from_future:
      return c.from_future;
    case DropReason::too_old:
      return c.too_old;
    case DropReason::oversized:
      return c.oversized;
    case DropReason::queue_overflow:
      return c.queue_overflow;
  }
  return c.unparsable;
}
}  // namespace

std::uint64_t TopicCounters::of(DropReason r) const { return counter_of(*this, r); }

std::string_view to_string(PeerChange c) { return c == PeerChange::joined ? "joined" : "left"; }

std::string_view to_string(LeftReason r) {
  switch (r) {
    case LeftReason::none:
      return "none";
    case LeftReason::writer_gone:
      return "writer_gone";
    case LeftReason::liveliness_lost:
      return "liveliness_lost";
    case LeftReason::data_timeout:
      return "data_timeout";
  }
  return "?";
}

namespace detail {

std::atomic<std::uint64_t>& AtomicCounters::of(DropReason r) { return counter_of(*this, r); }

TopicCounters AtomicCounters::snapshot(std::string_view topic) const {
  TopicCounters c;
  c.topic = std::string(topic);
  c.published = published.load();
  c.publish_failed = publish_failed.load();
  c.accepted = accepted.load();
  c.unparsable = unparsable.load();
  c.wrong_type = wrong_type.load();
  c.unsupported_schema = unsupported_schema.load();
  c.inconsistent_envelope = inconsistent_envelope.load();
  c.from_future = from_future.load();
  c.too_old = too_old.load();
  c.oversized = oversized.load();
  c.queue_overflow = queue_overflow.load();
  c.peers_joined = peers_joined.load();
  c.peers_left = peers_left.load();
  return c;
}

void RateLimitedLog::log(std::string_view topic, std::string_view what, std::string_view detail) {
  const auto now = std::chrono::steady_clock::now();
  std::string key = std::string(topic) + '|' + std::string(what);
  std::uint64_t suppressed = 0;
  {
    std::lock_guard lock(mutex_);
    Entry& e = entries_[key];
    if (e.last != std::chrono::steady_clock::time_point{} && now - e.last < std::chrono::seconds(1)) {
      ++e.suppressed;
      return;
    }
    e.last = now;
    suppressed = e.suppressed;
    e.suppressed = 0;
  }
  std::fprintf(stderr, "coopnav bus: %.*s: dropped sample (%.*s): %.*s", static_cast<int>(topic.size()),
               topic.data(), static_cast<int>(what.size()), what.data(), static_cast<int>(detail.size()),
               detail.data());
  if (suppressed > 0)
    std::fprintf(stderr, " (%llu more not logged)", static_cast<unsigned long long>(suppressed));
  std::fprintf(stderr, "\n");
}

BusState::BusState(BusOptions o) : options(std::move(o)) {
  if (!options.now_gps_ns) options.now_gps_ns = system_gps_now_ns;
  if (options.vehicle.empty())
    throw BusError("BusOptions::vehicle is empty: every sample is keyed by its vehicle");
  if (options.domain < 0 || options.domain > 232) throw BusError("DDS domain id must be 0..232");
  const std::string xml = load_config_xml(options.vendor, options.config_path);
  switch (options.vendor) {
    case Vendor::cyclone:
      participant = make_cyclone_participant(options.domain, xml);
      break;
    case Vendor::fastdds:
      participant = make_fastdds_participant(options.domain, xml);
      break;
    case Vendor::inproc:
      // No liveliness to assert and no thread: a stepped swarm stays deterministic.
      participant = make_inproc_participant(options.domain, options.now_gps_ns);
      return;
  }
  asserter = std::thread([this] {
    const auto period = std::chrono::nanoseconds(kLivelinessLeaseNs / 4);
    std::unique_lock lock(writers_mutex);
    while (!stop_cv.wait_for(lock, period, [this] { return stopping; })) {
      for (EnvelopeWriter* w : writers) w->assert_liveliness();
    }
  });
}

BusState::~BusState() {
  {
    std::lock_guard lock(writers_mutex);
    stopping = true;
  }
  stop_cv.notify_all();
  if (asserter.joinable()) asserter.join();
}

void BusState::add_writer(EnvelopeWriter* w) {
  std::lock_guard lock(writers_mutex);
  writers.insert(w);
}

void BusState::remove_writer(EnvelopeWriter* w) {
  std::lock_guard lock(writers_mutex);
  writers.erase(w);
}

}  // namespace detail

Bus::Bus(BusOptions options) : state_(std::make_shared<detail::BusState>(std::move(options))) {}
Bus::~Bus() {
  if (!state_->options.report_drops_at_close) return;
  for (const TopicCounters& c : counters()) {
    if (c.dropped() == 0) continue;
    std::string reasons;
    const std::pair<DropReason, std::uint64_t> by_reason[] = {
        {DropReason::unparsable, c.unparsable},
        {DropReason::wrong_type, c.wrong_type},
        {DropReason::unsupported_schema, c.unsupported_schema},
        {DropReason::inconsistent_envelope, c.inconsistent_envelope},
        {DropReason::from_future, c.from_future},
        {DropReason::too_old, c.too_old},
        {DropReason::oversized, c.oversized},
        {DropReason::queue_overflow, c.queue_overflow}};
    for (const auto& [r, n] : by_reason) {
      if (n == 0) continue;
      reasons += (reasons.empty() ? "" : ", ") + std::string(to_string(r)) + " " + std::to_string(n);
    }
    std::fprintf(stderr, "coopnav bus: %s closing: %s accepted %llu dropped %llu (%s)\n",
                 state_->options.vehicle.c_str(), c.topic.c_str(),
                 static_cast<unsigned long long>(c.accepted), static_cast<unsigned long long>(c.dropped()),
                 reasons.c_str());
  }
}

const std::string& Bus::vehicle() const { return state_->options.vehicle; }
Vendor Bus::vendor() const { return state_->options.vendor; }
int Bus::domain() const { return state_->options.domain; }
std::int64_t Bus::now_gps_ns() const { return state_->now_gps_ns(); }

std::vector<TopicCounters> Bus::counters() const {
  std::vector<TopicCounters> out;
  const auto table = topic_table();
  out.reserve(table.size());
  for (std::size_t i = 0; i < table.size(); ++i) out.push_back(state_->counters[i].snapshot(table[i].name));
  return out;
}

}  // namespace coopnav::bus
