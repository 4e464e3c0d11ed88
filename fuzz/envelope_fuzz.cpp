// The bus envelope (vehicle, subject, seq, stamp, payload) as any participant can write it, on
// every topic, into subscriptions of every message type: the envelope checks (size, age, clock),
// the Protobuf parse, the header checks against the envelope, the peer bookkeeping.
//
// Records (fuzz_support.hpp): tag = topic index (mod the table) and, in bits 6-7, a step of the
// clock; bytes = [n u8][vehicle (n mod 16)][m u8][subject (m mod 16)][seq u64][stamp - now i64]
// [payload].
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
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
#include "message_feed.hpp"

namespace {

using namespace coopnav;

struct AnySubscription {
  virtual ~AnySubscription() = default;
  virtual void drain() = 0;
};
template <class Msg>
struct TypedSubscription final : AnySubscription {
  TypedSubscription(const bus::Bus& b, std::string_view topic) : sub(b, topic, {}, {}, 4) {}
  void drain() override {
    while (auto r = sub.take()) (void)r->message.ByteSizeLong();
    (void)sub.take_peer_events();
  }
  bus::Subscription<Msg> sub;
};

std::unique_ptr<AnySubscription> subscribe(const bus::Bus& b, const bus::TopicSpec& spec) {
  const std::string_view t = spec.name;
  if (t == bus::topic::imu) return std::make_unique<TypedSubscription<v1::ImuSample>>(b, t);
  if (t == bus::topic::mag) return std::make_unique<TypedSubscription<v1::MagSample>>(b, t);
  if (t == bus::topic::gnss_raw) return std::make_unique<TypedSubscription<v1::GnssRawEpoch>>(b, t);
  if (t == bus::topic::gnss_ephemeris) return std::make_unique<TypedSubscription<v1::GnssEphemeris>>(b, t);
  if (t == bus::topic::gnss_fix) return std::make_unique<TypedSubscription<v1::GnssFix>>(b, t);
  if (t == bus::topic::cdgnss_baseline) return std::make_unique<TypedSubscription<v1::CdgnssBaseline>>(b, t);
  if (t == bus::topic::vision_los) return std::make_unique<TypedSubscription<v1::VisionLos>>(b, t);
  if (t == bus::topic::nav_state) return std::make_unique<TypedSubscription<v1::NavState>>(b, t);
  if (t == bus::topic::vehicle_status) return std::make_unique<TypedSubscription<v1::VehicleStatus>>(b, t);
  if (t == bus::topic::sim_truth) return std::make_unique<TypedSubscription<v1::SimTruth>>(b, t);
  return nullptr;
}

std::string take_string(std::span<const std::uint8_t>& b) {
  if (b.empty()) return {};
  const std::size_t n = std::min<std::size_t>(b[0] % 16, b.size() - 1);
  std::string s(reinterpret_cast<const char*>(b.data() + 1), n);
  b = b.subspan(1 + n);
  return s;
}
std::uint64_t take_u64(std::span<const std::uint8_t>& b) {
  std::uint64_t v = 0;
  const std::size_t n = std::min<std::size_t>(8, b.size());
  std::memcpy(&v, b.data(), n);
  b = b.subspan(n);
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bus::StepClock clock(fuzz::kStart_ns);
  const std::span<const bus::TopicSpec> table = bus::topic_table();
  std::map<std::string, std::unique_ptr<bus::Bus>> buses;
  std::map<std::pair<std::string, std::size_t>, std::unique_ptr<bus::detail::PublisherCore>> writers;
  {
    bus::Bus reader(bus::inproc::options("ground", clock, fuzz::kDomain));
    std::vector<std::unique_ptr<AnySubscription>> subs;
    for (const bus::TopicSpec& spec : table) subs.push_back(subscribe(reader, spec));
    fuzz::RecordReader records({data, size});
    while (const auto r = records.next()) {
      clock.advance_by(fuzz::kAdvance_ns[r->tag >> 6]);
      const std::size_t topic = (r->tag & 63) % table.size();
      std::span<const std::uint8_t> b = r->bytes;
      const std::string vehicle = take_string(b);
      const std::string subject = take_string(b);
      const std::uint64_t seq = take_u64(b);
      const std::uint64_t offset = take_u64(b);
      const auto stamp = static_cast<std::int64_t>(static_cast<std::uint64_t>(clock.now_gps_ns()) + offset);
      try {
        auto& bus = buses[vehicle];
        if (!bus) bus = std::make_unique<bus::Bus>(bus::inproc::options(vehicle, clock, fuzz::kDomain));
        auto& w = writers[{vehicle, topic}];
        if (!w)
          w = std::make_unique<bus::detail::PublisherCore>(*bus, table[topic].name,
                                                           table[topic].message_type);
        (void)w->write(subject, seq, stamp, b.data(), b.size());
      } catch (const std::exception&) {
        // a vehicle name the bus refuses
      }
      bus::inproc::check_deadlines(fuzz::kDomain);
      for (auto& s : subs)
        if (s) s->drain();
    }
    writers.clear();
    for (auto& s : subs)
      if (s) s->drain();
  }
  return 0;
}
