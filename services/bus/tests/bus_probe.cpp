// bus_probe: a small helper process for the multi-process bus tests and benchmarks.
//   bus_probe pub  --dds V --domain D --vehicle X --topic T [--count N] [--period-ms P] [--wait-readers R]
//                  [--subject S] [--linger-ms L]     (L < 0: until SIGTERM/SIGKILL)
//   bus_probe sub  --dds V --domain D --vehicle X --topic T [--expect N] [--timeout-ms T]
//   bus_probe swarm --dds V --domain D --vehicle X --expect-peers N [--timeout-ms T]
//   bus_probe echo --dds V --domain D --vehicle X --topic T --from VEHICLE   (republishes what VEHICLE sends)
// Output lines: READY, PUBLISHED n, MSG vehicle seq ok|mismatch, PEER joined|left vehicle reason mono_ns,
// PEERS n, DONE. Messages are sample_for_topic(topic, seq): the reader checks every field.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <thread>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "support/sample_messages.hpp"
#include "support/typed_topics.hpp"

namespace {

using namespace coopnav::bus;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::int64_t mono_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void say(const char* fmt, auto... args) {
  std::printf(fmt, args...);
  std::printf("\n");
  std::fflush(stdout);
}

struct Args {
  std::string mode, dds = "cyclone", vehicle = "probe", topic = std::string(topic::nav_state), subject, from;
  int domain = 0, count = 1, period_ms = 10, wait_readers = 1, linger_ms = 0, expect = 0, timeout_ms = 10000;
  int expect_peers = 0;
  std::string config;
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::invalid_argument("usage: bus_probe pub|sub|swarm|echo [options]");
  a.mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--dds")
      a.dds = v;
    else if (k == "--domain")
      a.domain = std::stoi(v);
    else if (k == "--vehicle")
      a.vehicle = v;
    else if (k == "--topic")
      a.topic = v;
    else if (k == "--subject")
      a.subject = v;
    else if (k == "--from")
      a.from = v;
    else if (k == "--count")
      a.count = std::stoi(v);
    else if (k == "--period-ms")
      a.period_ms = std::stoi(v);
    else if (k == "--wait-readers")
      a.wait_readers = std::stoi(v);
    else if (k == "--linger-ms")
      a.linger_ms = std::stoi(v);
    else if (k == "--expect")
      a.expect = std::stoi(v);
    else if (k == "--expect-peers")
      a.expect_peers = std::stoi(v);
    else if (k == "--timeout-ms")
      a.timeout_ms = std::stoi(v);
    else if (k == "--dds-config")
      a.config = v;
    else
      throw std::invalid_argument("unknown option " + k);
  }
  return a;
}

void print_peer(const PeerEvent& e) {
  say("PEER %s %s %s %lld", std::string(to_string(e.change)).c_str(), e.vehicle.c_str(),
      std::string(to_string(e.reason)).c_str(), static_cast<long long>(mono_ns()));
}

template <class Msg>
int run_pub(Bus& bus, const Args& a) {
  Publisher<Msg> pub(bus, a.topic);
  say("READY");
  const auto deadline = Clock::now() + std::chrono::milliseconds(a.timeout_ms);
  while (pub.matched_readers() < static_cast<std::size_t>(a.wait_readers) && Clock::now() < deadline &&
         !g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::uint64_t published = 0;
  for (int i = 1; (a.count < 0 || i <= a.count) && !g_stop; ++i) {
    auto m =
        coopnav::bus::testing::sample_for_topic(a.topic, static_cast<std::uint64_t>(i), bus.now_gps_ns());
    if (pub.publish(static_cast<Msg&>(*m), a.subject) == PublishResult::ok) ++published;
    if (a.count < 0 || i < a.count) std::this_thread::sleep_for(std::chrono::milliseconds(a.period_ms));
  }
  say("PUBLISHED %llu", static_cast<unsigned long long>(published));
  const auto end = Clock::now() + std::chrono::milliseconds(a.linger_ms);
  while (!g_stop && (a.linger_ms < 0 || Clock::now() < end))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  say("DONE");
  return 0;
}

template <class Msg>
int run_sub(Bus& bus, const Args& a) {
  std::atomic<int> received{0};
  auto handler = [&](const Msg& m, const SampleMeta& meta) {
    // The writer's sample seq (its loop index) is the seed; the header is rebuilt before comparing.
    Msg expected;
    const std::uint64_t seed = meta.seq;
    auto ref = coopnav::bus::testing::sample_for_topic(a.topic, seed, m.header().t_gps_ns());
    expected.CopyFrom(*ref);
    *expected.mutable_header() = m.header();
    const std::string diff = coopnav::bus::testing::difference(expected, m);
    say("MSG %s %llu %s", std::string(meta.vehicle).c_str(), static_cast<unsigned long long>(meta.seq),
        diff.empty() ? "ok" : "mismatch");
    ++received;
  };
  Subscription<Msg> sub(bus, a.topic, handler, print_peer);
  say("READY");
  const auto deadline = Clock::now() + std::chrono::milliseconds(a.timeout_ms);
  while (!g_stop && Clock::now() < deadline && (a.expect <= 0 || received < a.expect)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const TopicCounters c = sub.counters();
  say("COUNTERS accepted %llu dropped %llu", static_cast<unsigned long long>(c.accepted),
      static_cast<unsigned long long>(c.dropped()));
  say("DONE");
  return a.expect <= 0 || received >= a.expect ? 0 : 1;
}

template <class Msg>
int run_echo(Bus& bus, const Args& a) {
  // Republished from this thread, not from the listener: a Cyclone write that is
  // delivered to the same reader whose listener is running would wait for itself.
  Publisher<Msg> pub(bus, a.topic);
  Subscription<Msg> sub(bus, a.topic);
  say("READY");
  while (!g_stop) {
    if (!sub.wait(std::chrono::milliseconds(20))) continue;
    while (auto r = sub.take()) {
      if (r->vehicle == a.from) (void)pub.publish(r->message);
    }
  }
  say("DONE");
  return 0;
}

int run_swarm(Bus& bus, const Args& a) {
  // Each process publishes its latched status and reports how many other vehicles it sees.
  Publisher<coopnav::v1::VehicleStatus> pub(bus, topic::vehicle_status);
  std::mutex m;
  std::set<std::string> others;
  Subscription<coopnav::v1::VehicleStatus> sub(
      bus, topic::vehicle_status, [](const coopnav::v1::VehicleStatus&, const SampleMeta&) {},
      [&](const PeerEvent& e) {
        if (e.vehicle == a.vehicle) return;
        std::lock_guard lock(m);
        if (e.change == PeerChange::joined)
          others.insert(e.vehicle);
        else
          others.erase(e.vehicle);
      });
  say("READY");
  coopnav::v1::VehicleStatus status;
  status.set_service("bus_probe");
  status.set_state(coopnav::v1::SERVICE_STATE_RUNNING);
  std::size_t reported = static_cast<std::size_t>(-1);
  const auto deadline = Clock::now() + std::chrono::milliseconds(a.timeout_ms);
  while (!g_stop && Clock::now() < deadline) {
    status.mutable_header()->set_t_gps_ns(bus.now_gps_ns());
    (void)pub.publish(status, "bus_probe");
    std::size_t n;
    {
      std::lock_guard lock(m);
      n = others.size();
    }
    if (n != reported) {
      say("PEERS %zu", n);
      reported = n;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  say("DONE");
  return reported == static_cast<std::size_t>(a.expect_peers) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    const Args a = parse(argc, argv);
    BusOptions o;
    o.vendor = parse_vendor(a.dds);
    o.domain = a.domain;
    o.vehicle = a.vehicle;
    o.config_path = a.config;
    Bus bus(o);
    if (a.mode == "swarm") return run_swarm(bus, a);
    return coopnav::bus::testing::visit_topic(a.topic, [&]<class Msg>() {
      if (a.mode == "pub") return run_pub<Msg>(bus, a);
      if (a.mode == "sub") return run_sub<Msg>(bus, a);
      if (a.mode == "echo") return run_echo<Msg>(bus, a);
      throw std::invalid_argument("unknown mode " + a.mode);
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bus_probe: %s\n", e.what());
    return 2;
  }
}
