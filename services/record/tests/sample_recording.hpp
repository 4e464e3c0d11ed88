// Test support: vehicles on the in-process bus publishing every coopnav topic, fully filled
// messages with subjects where the topic has them, on a step clock; what a recording of them
// must hold.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/topics.hpp"
#include "support/sample_messages.hpp"
#include "support/typed_topics.hpp"

namespace coopnav::record::testing {

constexpr std::int64_t kStart = 1'400'000'000'000'000'000LL;

inline bus::BusOptions inproc(int domain, const std::string& vehicle, const bus::StepClock& clock) {
  bus::BusOptions o;
  o.vendor = bus::Vendor::inproc;
  o.domain = domain;
  o.vehicle = vehicle;
  o.now_gps_ns = clock.source();
  return o;
}

struct Sent {
  std::string topic, vehicle, subject, bytes;
  std::int64_t log_ns, stamp_ns;
};

// Publishes `n` rounds of every topic from chief and deputy1 (subjects where the topic has
// them), 10 ms apart; returns what was sent, as published (the bus fills the header).
inline std::vector<Sent> publish_rounds(int domain, bus::StepClock& clock, int n) {
  bus::Bus chief(inproc(domain, "chief", clock)), deputy(inproc(domain, "deputy1", clock));
  std::vector<Sent> sent;
  std::uint64_t seed = 1;
  struct Pub {
    std::function<std::string(std::int64_t, const std::string&, std::uint64_t)> publish;
  };
  std::vector<std::pair<bus::Bus*, std::vector<Pub>>> buses{{&chief, {}}, {&deputy, {}}};
  for (auto& [b, pubs] : buses) {
    for (const bus::TopicSpec& spec : bus::topic_table()) {
      pubs.push_back(bus::testing::visit_topic(spec.name, [&, b = b]<class Msg>() {
        auto p = std::make_shared<bus::Publisher<Msg>>(*b, spec.name);
        return Pub{[p, name = std::string(spec.name)](std::int64_t stamp, const std::string& subject,
                                                      std::uint64_t s) {
          auto m = bus::testing::sample_for_topic(name, s, stamp);
          Msg& msg = static_cast<Msg&>(*m);
          EXPECT_EQ(p->publish(msg, subject), bus::PublishResult::ok) << name;
          return msg.SerializeAsString();
        }};
      }));
    }
  }
  for (int i = 0; i < n; ++i) {
    clock.advance_by(10'000'000);
    for (auto& [b, pubs] : buses) {
      for (std::size_t t = 0; t < pubs.size(); ++t) {
        const bus::TopicSpec& spec = bus::topic_table()[t];
        const std::string subject = spec.subject.empty() ? "" : (i % 2 ? "G05" : "G07");
        const std::int64_t stamp = clock.now_gps_ns() - 3'000'000;
        sent.push_back(Sent{std::string(spec.name), b->vehicle(), subject,
                            pubs[t].publish(stamp, subject, seed++), clock.now_gps_ns(), stamp});
      }
    }
  }
  return sent;
}

}  // namespace coopnav::record::testing
