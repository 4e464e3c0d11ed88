#include "coopnav/services/record/recorder.hpp"

#include <deque>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/services/record/schemas.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"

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

struct AnySubscription {
  virtual ~AnySubscription() = default;
};

template <class Msg>
struct TypedSubscription final : AnySubscription {
  TypedSubscription(const bus::Bus& bus, std::size_t topic, Queue& queue)
      : sub(bus, bus::topic_table()[topic].name,
            [&bus, topic, &queue](const Msg& m, const bus::SampleMeta& meta) {
              // Log time at arrival, on the recorder's clock.
              queue.push(Sample{topic, std::string(meta.vehicle), std::string(meta.subject), meta.seq,
                                bus.now_gps_ns(), meta.stamp_ns, m.SerializeAsString()});
            }) {}
  bus::Subscription<Msg> sub;
};

std::unique_ptr<AnySubscription> subscribe(const bus::Bus& bus, std::size_t topic, Queue& queue) {
  const std::string_view type = bus::topic_table()[topic].message_type;
  auto make = [&]<class Msg>(Msg*) -> std::unique_ptr<AnySubscription> {
    if (type != Msg::descriptor()->full_name()) return nullptr;
    return std::make_unique<TypedSubscription<Msg>>(bus, topic, queue);
  };
  std::unique_ptr<AnySubscription> s;
  const auto try_all = [&](auto*... types) { (void)((s = make(types)) || ...); };
  try_all(static_cast<v1::ImuSample*>(nullptr), static_cast<v1::MagSample*>(nullptr),
          static_cast<v1::GnssRawEpoch*>(nullptr), static_cast<v1::GnssEphemeris*>(nullptr),
          static_cast<v1::GnssFix*>(nullptr), static_cast<v1::CdgnssBaseline*>(nullptr),
          static_cast<v1::VisionLos*>(nullptr), static_cast<v1::NavState*>(nullptr),
          static_cast<v1::VehicleStatus*>(nullptr), static_cast<v1::SimTruth*>(nullptr));
  if (!s) throw std::logic_error("recorder: no message type for " + std::string(type));
  return s;
}

}  // namespace

struct Recorder::Impl {
  McapWriter& writer;
  Queue queue;
  std::vector<std::size_t> topics;
  std::map<std::size_t, std::uint16_t> schema_of_topic;
  std::map<std::tuple<std::size_t, std::string, std::string>, std::uint16_t> channels;
  std::map<std::string, std::uint64_t> written;
  std::vector<std::unique_ptr<AnySubscription>> subscriptions;  // last: no handler runs after them

  Impl(bus::Bus& bus, McapWriter& w, RecorderOptions o) : writer(w), queue(o.max_queued) {
    const auto table = bus::topic_table();
    if (o.topics.empty()) {
      for (std::size_t i = 0; i < table.size(); ++i) topics.push_back(i);
    } else {
      for (const std::string& t : o.topics) topics.push_back(bus::topic_index(t));
    }
    for (const std::size_t t : topics) written[std::string(table[t].name)] = 0;
    for (const std::size_t t : topics) subscriptions.push_back(subscribe(bus, t, queue));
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

}  // namespace coopnav::record
