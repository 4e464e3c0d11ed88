#include "coopnav/services/record/recorder.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/record/raw_subscription.hpp"
#include "coopnav/services/record/schemas.hpp"
#include "coopnav/services/record/standard.hpp"

namespace coopnav::record {
namespace {

std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Sample {
  std::size_t topic = 0;  // index in the topic table
  std::string vehicle, subject;
  std::uint64_t seq = 0;
  std::int64_t log_ns = 0, publish_ns = 0;
  std::string bytes;
  std::int64_t arrival_steady_ns = 0;  // wall time of arrival, for the record-to-disk latency
};

// Latencies in 1 ms bins up to a minute (beyond: the last bin), the maximum kept exactly.
class LatencyHistogram {
 public:
  void add(std::int64_t latency_ns) {
    const std::int64_t ms = std::max<std::int64_t>(latency_ns, 0) / 1'000'000;
    ++bins_[static_cast<std::size_t>(std::min<std::int64_t>(ms, kBins - 1))];
    ++count_;
    max_ns_ = std::max(max_ns_, latency_ns);
  }
  DiskLatency summary() const {
    DiskLatency d;
    d.messages = count_;
    d.p50_ms = percentile_ms(0.50);
    d.p99_ms = percentile_ms(0.99);
    d.max_ms = static_cast<double>(max_ns_) * 1e-6;
    return d;
  }

 private:
  static constexpr std::int64_t kBins = 60'000;
  // The upper edge of the bin that holds the fraction p of the samples.
  double percentile_ms(double p) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(p * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= rank) return std::min(static_cast<double>(i + 1), static_cast<double>(max_ns_) * 1e-6);
    }
    return static_cast<double>(max_ns_) * 1e-6;
  }
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

class Queue {
 public:
  explicit Queue(std::size_t max) : max_(max) {}
  void push(Sample s) {
    std::lock_guard lock(mutex_);
    if (q_.size() >= max_) {
      q_.pop_front();
      ++dropped_;
    }
    q_.push_back(std::move(s));
  }
  std::deque<Sample> take() {
    std::lock_guard lock(mutex_);
    std::deque<Sample> out;
    out.swap(q_);
    return out;
  }
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<Sample> q_;
  std::size_t max_;
  std::uint64_t dropped_ = 0;
};

}  // namespace

struct Recorder::Impl {
  McapWriter& writer;
  Queue queue;
  std::vector<std::size_t> topics;
  std::map<std::size_t, std::uint16_t> schema_of_topic;
  std::map<std::tuple<std::size_t, std::string, std::string>, std::uint16_t> channels;
  std::map<std::string, std::uint64_t> written;
  std::vector<std::int64_t> unflushed_arrivals_ns;  // written since the last flush
  std::unique_ptr<LatencyHistogram> latency = std::make_unique<LatencyHistogram>();
  // The standard Foxglove messages: schema per type, channel per (topic, vehicle).
  std::map<std::string, std::uint16_t, std::less<>> schema_of_type;
  std::map<std::pair<std::string, std::string>, std::uint16_t> standard_channels;
  std::uint64_t standard_written = 0;
  std::vector<std::unique_ptr<RawSubscription>> subscriptions;  // last: no handler runs after them

  bool standard = true;

  Impl(bus::Bus& bus, McapWriter& w, RecorderOptions o)
      : writer(w), queue(o.max_queued), standard(o.standard_messages) {
    const auto table = bus::topic_table();
    if (o.topics.empty()) {
      for (std::size_t i = 0; i < table.size(); ++i) topics.push_back(i);
    } else {
      for (const std::string& t : o.topics) topics.push_back(bus::topic_index(t));
    }
    for (const std::size_t t : topics) written[std::string(table[t].name)] = 0;
    for (const std::size_t t : topics) {
      subscriptions.push_back(subscribe_raw(bus, t, [this](RawSample&& r) {
        queue.push(Sample{r.topic, std::string(r.vehicle), std::string(r.subject), r.seq, r.log_ns,
                          r.publish_ns, std::move(r.bytes), steady_now_ns()});
      }));
    }
  }

  std::uint16_t channel(const Sample& s) {
    const auto key = std::make_tuple(s.topic, s.vehicle, s.subject);
    if (const auto it = channels.find(key); it != channels.end()) return it->second;
    const bus::TopicSpec& spec = bus::topic_table()[s.topic];
    auto schema = schema_of_topic.find(s.topic);
    if (schema == schema_of_topic.end()) {
      const std::string type(spec.message_type);
      schema =
          schema_of_topic.emplace(s.topic, writer.add_schema(type, "protobuf", file_descriptor_set(type)))
              .first;
    }
    const std::uint16_t id = writer.add_channel(schema->second, std::string(spec.name), "protobuf",
                                                {{kVehicleKey, s.vehicle}, {kSubjectKey, s.subject}});
    channels.emplace(key, id);
    return id;
  }

  std::uint16_t standard_channel(const StandardMessage& m, const std::string& vehicle) {
    const auto key = std::make_pair(m.topic, vehicle);
    if (const auto it = standard_channels.find(key); it != standard_channels.end()) return it->second;
    auto schema = schema_of_type.find(m.type);
    if (schema == schema_of_type.end()) {
      const std::string type(m.type);
      schema =
          schema_of_type.emplace(type, writer.add_schema(type, "protobuf", file_descriptor_set(type))).first;
    }
    const std::uint16_t id =
        writer.add_channel(schema->second, m.topic, "protobuf", {{kVehicleKey, vehicle}, {kSubjectKey, ""}});
    standard_channels.emplace(key, id);
    return id;
  }
};

Recorder::Recorder(bus::Bus& bus, McapWriter& writer, RecorderOptions options)
    : impl_(std::make_unique<Impl>(bus, writer, std::move(options))) {}

Recorder::~Recorder() = default;

std::size_t Recorder::poll() {
  std::deque<Sample> batch = impl_->queue.take();
  const auto table = bus::topic_table();
  for (const Sample& s : batch) {
    impl_->writer.write(impl_->channel(s), static_cast<std::uint32_t>(s.seq),
                        static_cast<std::uint64_t>(s.log_ns), static_cast<std::uint64_t>(s.publish_ns),
                        s.bytes.data(), s.bytes.size());
    ++impl_->written[std::string(table[s.topic].name)];
    impl_->unflushed_arrivals_ns.push_back(s.arrival_steady_ns);
    if (!impl_->standard) continue;
    for (const StandardMessage& m : standard_messages(table[s.topic].name, s.bytes)) {
      impl_->writer.write(impl_->standard_channel(m, s.vehicle), static_cast<std::uint32_t>(s.seq),
                          static_cast<std::uint64_t>(s.log_ns), static_cast<std::uint64_t>(s.publish_ns),
                          m.bytes.data(), m.bytes.size());
      ++impl_->standard_written;
    }
  }
  return batch.size();
}

void Recorder::flush() {
  impl_->writer.flush();
  const std::int64_t now_ns = steady_now_ns();
  for (const std::int64_t arrival_ns : impl_->unflushed_arrivals_ns) impl_->latency->add(now_ns - arrival_ns);
  impl_->unflushed_arrivals_ns.clear();
}

DiskLatency Recorder::disk_latency() const { return impl_->latency->summary(); }

std::vector<std::string> Recorder::topics() const {
  std::vector<std::string> out;
  for (const std::size_t t : impl_->topics) out.emplace_back(bus::topic_table()[t].name);
  return out;
}

std::map<std::string, std::uint64_t> Recorder::written() const { return impl_->written; }
std::uint64_t Recorder::dropped_queue_full() const { return impl_->queue.dropped(); }
std::uint64_t Recorder::standard_written() const { return impl_->standard_written; }

}  // namespace coopnav::record
