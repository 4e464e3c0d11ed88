// Decoded messages for the services' nodes: each record of the input (fuzz_support.hpp) is one
// Protobuf message, published on the in-process bus by one of a few vehicles, so that it reaches
// the node through the real Subscription path (envelope checks, header checks) and the node's
// handlers see every field as the fuzzer wrote it. Only the header's time is pulled into the bus's
// acceptance window (else nearly every input would stop at bus.too_old / bus.from_future, which
// the envelope harness covers).
//
// Record tag: bits 0-3 the topic (index into the harness's list), bits 4-5 the sender, bits 6-7
// how far the step clock moves first (0, 10 ms, 200 ms, 3 s). Record bytes: [n u8][n bytes of
// subject (n mod 32)][the serialized message].
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "fuzz_support.hpp"

namespace coopnav::fuzz {

inline constexpr std::int64_t kStart_ns = 1'300'000'000'000'000'000;
inline constexpr int kDomain = 229;  // in-process only: no DDS traffic
inline constexpr std::array<const char*, 4> kSenders = {"chief", "deputy1", "deputy2", "ground"};
inline constexpr std::array<std::int64_t, 4> kAdvance_ns = {0, 10'000'000, 200'000'000, 3'000'000'000};

class MessageFeed {
 public:
  explicit MessageFeed(bus::StepClock& clock) : clock_(clock) {}

  // Adds the topic at the next index: `Msg` published on `topic`.
  template <class Msg>
  void add_topic(std::string_view topic) {
    topics_.push_back([this, topic](int sender, const std::string& subject, std::span<const std::uint8_t> b) {
      Msg m;
      if (b.size() > 0xFFFF || !m.ParseFromArray(b.data(), static_cast<int>(b.size()))) return;
      m.mutable_header()->set_t_gps_ns(in_window(m.header().t_gps_ns()));
      publisher<Msg>(sender, topic).publish(m, subject);
    });
  }

  // Adds a topic at the next index whose records go to `handle` instead of the bus (a node's input
  // from its own process, such as the chief's receiver).
  void add_direct(std::function<void(int, const std::string&, std::span<const std::uint8_t>)> handle) {
    topics_.push_back(std::move(handle));
  }

  bus::Bus& bus_of(int sender) {
    auto& b = buses_[static_cast<std::size_t>(sender)];
    if (!b)
      b = std::make_unique<bus::Bus>(
          bus::inproc::options(kSenders[static_cast<std::size_t>(sender)], clock_, kDomain));
    return *b;
  }

  // Delivers every record; `after` runs after each one with the clock's time.
  void run(std::span<const std::uint8_t> data, const std::function<void(std::int64_t)>& after) {
    if (topics_.empty()) return;
    RecordReader reader(data);
    while (const auto r = reader.next()) {
      clock_.advance_by(kAdvance_ns[r->tag >> 6]);
      const int sender = (r->tag >> 4) & 3;
      std::span<const std::uint8_t> b = r->bytes;
      std::string subject;
      if (!b.empty()) {
        const std::size_t n = std::min<std::size_t>(b[0] % 32, b.size() - 1);
        subject.assign(reinterpret_cast<const char*>(b.data() + 1), n);
        b = b.subspan(1 + n);
      }
      topics_[(r->tag & 15) % topics_.size()](sender, subject, b);
      bus::inproc::check_deadlines(kDomain);
      after(clock_.now_gps_ns());
    }
  }

 private:
  // The fuzzer's time where the bus accepts it (within the last 30 s or up to 1 s ahead), kept as
  // written when it is there already.
  std::int64_t in_window(std::int64_t t) const {
    const std::int64_t now = clock_.now_gps_ns();
    if (t >= now - 30'000'000'000 && t <= now + 1'000'000'000) return t;
    return now - static_cast<std::int64_t>(static_cast<std::uint64_t>(t) % 31'000'000'000ULL) + 1'000'000'000;
  }

  template <class Msg>
  bus::Publisher<Msg>& publisher(int sender, std::string_view topic) {
    auto& p = publishers_[{sender, std::string(topic)}];
    if (!p) p = std::make_shared<Holder<Msg>>(bus_of(sender), topic);
    return static_cast<Holder<Msg>&>(*p).pub;
  }

  struct HolderBase {
    virtual ~HolderBase() = default;
  };
  template <class Msg>
  struct Holder final : HolderBase {
    Holder(bus::Bus& b, std::string_view topic) : pub(b, topic) {}
    bus::Publisher<Msg> pub;
  };

  bus::StepClock& clock_;
  std::array<std::unique_ptr<bus::Bus>, kSenders.size()> buses_;
  std::vector<std::function<void(int, const std::string&, std::span<const std::uint8_t>)>> topics_;
  std::map<std::pair<int, std::string>, std::shared_ptr<HolderBase>> publishers_;

 public:
  // Publishers go before their buses.
  ~MessageFeed() { publishers_.clear(); }
};

}  // namespace coopnav::fuzz
