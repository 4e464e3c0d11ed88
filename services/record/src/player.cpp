#include "coopnav/services/record/player.hpp"

#include <algorithm>
#include <stdexcept>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/record/recorder.hpp"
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

struct Player::AnyPublisher {
  virtual ~AnyPublisher() = default;
  // false: the payload does not decode (why "decode_failed") or the bus refused it.
  virtual bool publish(const RecordedMessage& m, std::string& why) = 0;
};

namespace {
using AnyPublisher = Player::AnyPublisher;

template <class Msg>
struct TypedPublisher final : AnyPublisher {
  TypedPublisher(const bus::Bus& bus, std::string_view topic) : pub(bus, topic) {}
  bool publish(const RecordedMessage& m, std::string& why) override {
    if (m.data.size() > static_cast<std::size_t>(INT32_MAX) ||
        !msg.ParseFromArray(m.data.data(), static_cast<int>(m.data.size()))) {
      why = "replay.decode_failed";
      return false;
    }
    const bus::PublishResult r = pub.publish(msg, m.subject);
    if (r == bus::PublishResult::ok) return true;
    why = "replay." + std::string(bus::to_string(r));
    return false;
  }
  bus::Publisher<Msg> pub;
  Msg msg;
};

std::unique_ptr<AnyPublisher> make_publisher(const bus::Bus& bus, std::size_t topic) {
  const bus::TopicSpec& spec = bus::topic_table()[topic];
  auto make = [&]<class Msg>(Msg*) -> std::unique_ptr<AnyPublisher> {
    if (spec.message_type != Msg::descriptor()->full_name()) return nullptr;
    return std::make_unique<TypedPublisher<Msg>>(bus, spec.name);
  };
  std::unique_ptr<AnyPublisher> p;
  const auto try_all = [&](auto*... types) { (void)((p = make(types)) || ...); };
  try_all(static_cast<v1::ImuSample*>(nullptr), static_cast<v1::MagSample*>(nullptr),
          static_cast<v1::GnssRawEpoch*>(nullptr), static_cast<v1::GnssEphemeris*>(nullptr),
          static_cast<v1::GnssFix*>(nullptr), static_cast<v1::CdgnssBaseline*>(nullptr),
          static_cast<v1::VisionLos*>(nullptr), static_cast<v1::NavState*>(nullptr),
          static_cast<v1::VehicleStatus*>(nullptr), static_cast<v1::SimTruth*>(nullptr));
  if (!p) throw std::logic_error("replay: no message type for " + std::string(spec.message_type));
  return p;
}

}  // namespace

Recording load_recording(const std::string& path, const std::vector<std::string>& topics) {
  std::set<std::size_t> wanted;
  for (const std::string& t : topics) wanted.insert(bus::topic_index(t));
  Recording rec;
  const ReadResult r = read_mcap(path, [&](const Message& m, const Channel& ch) {
    std::size_t topic = 0;
    try {
      topic = bus::topic_index(ch.topic);
    } catch (const std::invalid_argument&) {
      ++rec.skipped["replay.unknown_topic"];
      return;
    }
    if (!wanted.empty() && wanted.count(topic) == 0) return;
    if (ch.message_encoding != "protobuf") {
      ++rec.skipped["replay.not_protobuf"];
      return;
    }
    const auto vehicle = ch.metadata.find(kVehicleKey);
    if (vehicle == ch.metadata.end() || vehicle->second.empty()) {
      ++rec.skipped["replay.no_vehicle"];
      return;
    }
    const auto subject = ch.metadata.find(kSubjectKey);
    rec.messages.push_back(RecordedMessage{
        topic, vehicle->second, subject == ch.metadata.end() ? std::string() : subject->second, m.sequence,
        static_cast<std::int64_t>(m.log_time_ns), static_cast<std::int64_t>(m.publish_time_ns), m.data});
  });
  rec.truncated = r.truncated;
  rec.truncation = r.truncation;
  std::stable_sort(rec.messages.begin(), rec.messages.end(),
                   [](const RecordedMessage& a, const RecordedMessage& b) { return a.log_ns < b.log_ns; });
  return rec;
}

struct Player::Sender {
  std::unique_ptr<bus::Bus> bus;
  std::map<std::size_t, std::unique_ptr<AnyPublisher>> publishers;
};

Player::Player(BusFactory make_bus) : make_bus_(std::move(make_bus)) {}
Player::~Player() = default;

Player::AnyPublisher& Player::publisher(const RecordedMessage& m) {
  auto it = senders_.find(m.vehicle);
  if (it == senders_.end()) {
    auto s = std::make_unique<Sender>();
    s->bus = make_bus_(m.vehicle);
    it = senders_.emplace(m.vehicle, std::move(s)).first;
  }
  Sender& s = *it->second;
  auto p = s.publishers.find(m.topic);
  if (p == s.publishers.end()) p = s.publishers.emplace(m.topic, make_publisher(*s.bus, m.topic)).first;
  return *p->second;
}

void Player::prepare(const RecordedMessage& m) { (void)publisher(m); }

bool Player::publish(const RecordedMessage& m) {
  std::string why;
  if (!publisher(m).publish(m, why)) {
    ++refused_[why];
    return false;
  }
  ++published_;
  return true;
}

std::vector<const bus::Bus*> Player::buses() const {
  std::vector<const bus::Bus*> out;
  for (const auto& [v, s] : senders_) out.push_back(s->bus.get());
  return out;
}

}  // namespace coopnav::record
