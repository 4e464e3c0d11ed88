#include "coopnav/services/record/recorder.hpp"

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

struct Sample {
  std::size_t topic = 0;  // index in the topic table
  std::string vehicle, subject;
  std::uint64_t seq = 0;
  std::int64_t log_ns = 0, publish_ns = 0;
  std::string bytes;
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
                          r.publish_ns, std::move(r.bytes)});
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

std::vector<std::string> Recorder::topics() const {
  std::vector<std::string> out;
  for (const std::size_t t : impl_->topics) out.emplace_back(bus::topic_table()[t].name);
  return out;
}

std::map<std::string, std::uint64_t> Recorder::written() const { return impl_->written; }
std::uint64_t Recorder::dropped_queue_full() const { return impl_->queue.dropped(); }
std::uint64_t Recorder::standard_written() const { return impl_->standard_written; }

}  // namespace coopnav::record
