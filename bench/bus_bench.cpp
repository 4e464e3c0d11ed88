// The bus's hot paths: encode + publish + receive + decode latency against an
// echo process (bus_probe echo), per backend and mixed, beside a plain vendor
// ping-pong with the same envelope, QoS, configuration and echo mechanism
// (bench_plain_echo), and the throughput of gnss/raw epochs and nav/state
// samples. One-way latency = round trip / 2.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/testing/processes.hpp"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "plain_pingpong.hpp"
#include "support/sample_messages.hpp"

namespace {

using namespace coopnav::bus;
using namespace std::chrono_literals;

// A NavState whose serialized size is about `bytes` (the covariance grows).
coopnav::v1::NavState sized_state(std::size_t bytes, std::int64_t stamp) {
  coopnav::v1::NavState s;
  s.mutable_header()->set_t_gps_ns(stamp);
  s.mutable_header()->set_vehicle("ping");
  s.mutable_header()->set_message_type("coopnav.v1.NavState");
  s.mutable_header()->set_schema(coopnav::v1::SCHEMA_VERSION_1);
  s.mutable_header()->set_seq(1);
  s.mutable_position()->set_lat_rad(0.7);
  s.mutable_position()->set_lon_rad(0.2);
  s.mutable_position()->set_height_m(120.0);
  auto* cov = s.mutable_error_covariance();
  cov->set_rows(1);
  while (s.ByteSizeLong() + 8 <= bytes) cov->add_values(1e-3 * cov->values_size());
  cov->set_cols(static_cast<std::uint32_t>(cov->values_size()));
  return s;
}

// Times each round trip and reports the one-way p50 / p99 (us) and lost samples.
template <class SendAndWait>
void measure(benchmark::State& state, SendAndWait send_and_wait) {
  std::vector<double> one_way_us;
  one_way_us.reserve(100000);
  std::int64_t lost = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    lost += send_and_wait() ? 0 : 1;
    const auto t1 = std::chrono::steady_clock::now();
    if (one_way_us.size() < one_way_us.capacity()) {
      one_way_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 2.0);
    }
  }
  std::sort(one_way_us.begin(), one_way_us.end());
  if (!one_way_us.empty()) {
    state.counters["p50_us"] = one_way_us[one_way_us.size() / 2];
    state.counters["p99_us"] = one_way_us[std::min(one_way_us.size() - 1, one_way_us.size() * 99 / 100)];
  }
  state.counters["lost"] = static_cast<double>(lost);
}

void round_trip(benchmark::State& state, Vendor mine, Vendor echo_vendor) {
  const auto bytes = static_cast<std::size_t>(state.range(0));
  const int domain = 210 + 2 * static_cast<int>(mine) + static_cast<int>(echo_vendor);
  coopnav::testing::ProcessGroup group;
  auto& echo = group.start({COOPNAV_BUS_PROBE, "echo", "--dds", std::string(to_string(echo_vendor)),
                            "--domain", std::to_string(domain), "--vehicle", "echo", "--topic",
                            std::string(topic::nav_state), "--from", "ping"});
  if (!echo.wait_for_line("READY", 10s)) {
    state.SkipWithError("echo process did not start");
    return;
  }
  BusOptions o;
  o.vendor = mine;
  o.domain = domain;
  o.vehicle = "ping";
  Bus bus(o);
  // The echo keeps the stamp: it identifies the returning sample.
  std::mutex mutex;
  std::condition_variable cv;
  std::int64_t returned = 0;
  Publisher<coopnav::v1::NavState> pub(bus, topic::nav_state);
  Subscription<coopnav::v1::NavState> sub(bus, topic::nav_state,
                                          [&](const coopnav::v1::NavState& m, const SampleMeta& meta) {
                                            if (meta.vehicle != "echo") return;
                                            {
                                              std::lock_guard lock(mutex);
                                              returned = m.header().t_gps_ns();
                                            }
                                            cv.notify_one();
                                          });
  auto send_and_wait = [&](coopnav::v1::NavState& m) {
    std::int64_t stamp = bus.now_gps_ns();
    m.mutable_header()->set_t_gps_ns(stamp);
    pub.publish(m);
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, 1s, [&] { return returned == stamp; });
  };
  const auto wait_until = std::chrono::steady_clock::now() + 10s;
  while ((pub.matched_readers() < 2 || sub.matched_writers() < 2) &&
         std::chrono::steady_clock::now() < wait_until) {
    std::this_thread::sleep_for(5ms);
  }
  coopnav::v1::NavState msg = sized_state(bytes, bus.now_gps_ns());
  // Warm up: the echo's writer must be matched to our reader before timing.
  int warm = 0;
  for (int i = 0; i < 200 && warm < 50; ++i) warm += send_and_wait(msg) ? 1 : 0;
  if (warm < 50) {
    std::fprintf(stderr, "%s\n", group.report().c_str());
    state.SkipWithError("the echo does not answer");
    return;
  }
  measure(state, [&] { return send_and_wait(msg); });
  state.counters["payload_B"] = static_cast<double>(msg.ByteSizeLong());
}

void BM_Latency_Cyclone(benchmark::State& s) { round_trip(s, Vendor::cyclone, Vendor::cyclone); }
void BM_Latency_Fastdds(benchmark::State& s) { round_trip(s, Vendor::fastdds, Vendor::fastdds); }
void BM_Latency_CycloneToFastddsEcho(benchmark::State& s) { round_trip(s, Vendor::cyclone, Vendor::fastdds); }
void BM_Latency_FastddsToCycloneEcho(benchmark::State& s) { round_trip(s, Vendor::fastdds, Vendor::cyclone); }
BENCHMARK(BM_Latency_Cyclone)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_Latency_Fastdds)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_Latency_CycloneToFastddsEcho)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_Latency_FastddsToCycloneEcho)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();

// The plain vendor ping-pong: the same envelope bytes (a serialized NavState of the
// same size), topic, QoS and loopback configuration, and the same mechanism as
// BM_Latency_*: the echo's listener queues, its main thread republishes; here the
// listener notifies the waiting main thread. No Protobuf, no checks, no counters.
struct PlainPing {
  std::mutex mutex;
  std::condition_variable cv;
  std::int64_t returned = 0;
  static void on_sample(void* context, std::string_view vehicle, std::uint64_t, std::int64_t stamp_ns,
                        const std::uint8_t*, std::size_t) {
    if (vehicle != "echo") return;
    auto* self = static_cast<PlainPing*>(context);
    {
      std::lock_guard lock(self->mutex);
      self->returned = stamp_ns;
    }
    self->cv.notify_one();
  }
};

void plain_round_trip(benchmark::State& state, Vendor vendor) {
  const auto bytes = static_cast<std::size_t>(state.range(0));
  const int domain = 230 + static_cast<int>(vendor);
  coopnav::testing::ProcessGroup group;
  auto& echo = group.start(
      {COOPNAV_PLAIN_ECHO, "--dds", std::string(to_string(vendor)), "--domain", std::to_string(domain)});
  if (!echo.wait_for_line("READY", 10s)) {
    state.SkipWithError("echo process did not start");
    return;
  }
  PlainPing ping;
  auto endpoint =
      coopnav::bench::make_plain_endpoint(vendor, domain, std::string(loopback_config_xml(vendor)),
                                          find_topic(topic::nav_state), &PlainPing::on_sample, &ping);
  const std::string payload = sized_state(bytes, 1).SerializeAsString();
  const auto* data = reinterpret_cast<const std::uint8_t*>(payload.data());
  const std::string me = "ping";
  std::uint64_t seq = 0;
  auto send_and_wait = [&] {
    const std::int64_t stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    endpoint->write(me, ++seq, stamp, data, payload.size());
    std::unique_lock lock(ping.mutex);
    return ping.cv.wait_for(lock, 1s, [&] { return ping.returned == stamp; });
  };
  const auto wait_until = std::chrono::steady_clock::now() + 10s;
  while ((endpoint->matched_readers() < 2 || endpoint->matched_writers() < 2) &&
         std::chrono::steady_clock::now() < wait_until) {
    std::this_thread::sleep_for(5ms);
  }
  int warm = 0;
  for (int i = 0; i < 200 && warm < 50; ++i) warm += send_and_wait() ? 1 : 0;
  if (warm < 50) {
    std::fprintf(stderr, "%s\n", group.report().c_str());
    state.SkipWithError("the echo does not answer");
    return;
  }
  measure(state, send_and_wait);
  state.counters["payload_B"] = static_cast<double>(payload.size());
}

void BM_PlainLatency_Cyclone(benchmark::State& s) { plain_round_trip(s, Vendor::cyclone); }
void BM_PlainLatency_Fastdds(benchmark::State& s) { plain_round_trip(s, Vendor::fastdds); }
BENCHMARK(BM_PlainLatency_Cyclone)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_PlainLatency_Fastdds)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();

// Plain and bus ping-pong side by side (one vendor, or mixed): both echoes run, and each
// iteration makes one plain and one bus round trip, so that both see the same
// load on a shared machine. Reports both p50 / p99 and their difference.
std::pair<double, double> percentiles(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return {0.0, 0.0};
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)]};
}

void paired_round_trip(benchmark::State& state, Vendor vendor, Vendor echo_vendor) {
  const auto bytes = static_cast<std::size_t>(state.range(0));
  // ids <= 232: 200-203 one vendor, 214-217 mixed.
  const int plain_domain = (vendor == echo_vendor ? 200 : 214) + 2 * static_cast<int>(vendor);
  const int bus_domain = plain_domain + 1;
  coopnav::testing::ProcessGroup group;
  // One at a time: start() may move the processes it already holds.
  const bool plain_ready = group
                               .start({COOPNAV_PLAIN_ECHO, "--dds", std::string(to_string(echo_vendor)),
                                       "--domain", std::to_string(plain_domain)})
                               .wait_for_line("READY", 10s)
                               .has_value();
  const bool bus_ready = group
                             .start({COOPNAV_BUS_PROBE, "echo", "--dds", std::string(to_string(echo_vendor)),
                                     "--domain", std::to_string(bus_domain), "--vehicle", "echo", "--topic",
                                     std::string(topic::nav_state), "--from", "ping"})
                             .wait_for_line("READY", 10s)
                             .has_value();
  if (!plain_ready || !bus_ready) {
    std::fprintf(stderr, "%s\n", group.report().c_str());
    state.SkipWithError("echo processes did not start");
    return;
  }
  // Plain side.
  PlainPing ping;
  auto endpoint =
      coopnav::bench::make_plain_endpoint(vendor, plain_domain, std::string(loopback_config_xml(vendor)),
                                          find_topic(topic::nav_state), &PlainPing::on_sample, &ping);
  const std::string payload = sized_state(bytes, 1).SerializeAsString();
  const auto* data = reinterpret_cast<const std::uint8_t*>(payload.data());
  const std::string me = "ping";
  std::uint64_t seq = 0;
  auto plain_send_and_wait = [&] {
    const std::int64_t stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    endpoint->write(me, ++seq, stamp, data, payload.size());
    std::unique_lock lock(ping.mutex);
    return ping.cv.wait_for(lock, 1s, [&] { return ping.returned == stamp; });
  };
  // Bus side (as round_trip above).
  BusOptions o;
  o.vendor = vendor;
  o.domain = bus_domain;
  o.vehicle = "ping";
  Bus bus(o);
  std::mutex mutex;
  std::condition_variable cv;
  std::int64_t returned = 0;
  Publisher<coopnav::v1::NavState> pub(bus, topic::nav_state);
  Subscription<coopnav::v1::NavState> sub(bus, topic::nav_state,
                                          [&](const coopnav::v1::NavState& m, const SampleMeta& meta) {
                                            if (meta.vehicle != "echo") return;
                                            {
                                              std::lock_guard lock(mutex);
                                              returned = m.header().t_gps_ns();
                                            }
                                            cv.notify_one();
                                          });
  coopnav::v1::NavState msg = sized_state(bytes, bus.now_gps_ns());
  auto bus_send_and_wait = [&] {
    const std::int64_t stamp = bus.now_gps_ns();
    msg.mutable_header()->set_t_gps_ns(stamp);
    pub.publish(msg);
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, 1s, [&] { return returned == stamp; });
  };
  const auto wait_until = std::chrono::steady_clock::now() + 10s;
  while ((endpoint->matched_readers() < 2 || endpoint->matched_writers() < 2 || pub.matched_readers() < 2 ||
          sub.matched_writers() < 2) &&
         std::chrono::steady_clock::now() < wait_until) {
    std::this_thread::sleep_for(5ms);
  }
  int warm = 0;
  for (int i = 0; i < 400 && warm < 100; ++i) warm += (plain_send_and_wait() && bus_send_and_wait()) ? 1 : 0;
  if (warm < 100) {
    std::fprintf(stderr, "%s\n", group.report().c_str());
    state.SkipWithError("an echo does not answer");
    return;
  }
  std::vector<double> plain_us, bus_us;
  plain_us.reserve(100000);
  bus_us.reserve(100000);
  std::int64_t lost = 0;
  const auto time_one = [&](auto& send_and_wait, std::vector<double>& out) {
    const auto t0 = std::chrono::steady_clock::now();
    lost += send_and_wait() ? 0 : 1;
    const auto t1 = std::chrono::steady_clock::now();
    if (out.size() < out.capacity())
      out.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 2.0);
  };
  bool bus_first = false;
  for (auto _ : state) {
    // Alternate the order so that neither side always follows the other.
    if (bus_first) time_one(bus_send_and_wait, bus_us);
    time_one(plain_send_and_wait, plain_us);
    if (!bus_first) time_one(bus_send_and_wait, bus_us);
    bus_first = !bus_first;
  }
  const auto [plain_p50, plain_p99] = percentiles(plain_us);
  const auto [bus_p50, bus_p99] = percentiles(bus_us);
  state.counters["plain_p50_us"] = plain_p50;
  state.counters["plain_p99_us"] = plain_p99;
  state.counters["bus_p50_us"] = bus_p50;
  state.counters["bus_p99_us"] = bus_p99;
  state.counters["added_p50_us"] = bus_p50 - plain_p50;
  state.counters["added_p99_us"] = bus_p99 - plain_p99;
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["payload_B"] = static_cast<double>(payload.size());
}

void BM_PairedLatency_Cyclone(benchmark::State& s) { paired_round_trip(s, Vendor::cyclone, Vendor::cyclone); }
void BM_PairedLatency_Fastdds(benchmark::State& s) { paired_round_trip(s, Vendor::fastdds, Vendor::fastdds); }
// Mixed: this process on one vendor, both echoes (plain and bus) on the other.
void BM_PairedLatency_CycloneToFastddsEcho(benchmark::State& s) {
  paired_round_trip(s, Vendor::cyclone, Vendor::fastdds);
}
void BM_PairedLatency_FastddsToCycloneEcho(benchmark::State& s) {
  paired_round_trip(s, Vendor::fastdds, Vendor::cyclone);
}
BENCHMARK(BM_PairedLatency_Cyclone)->Arg(256)->Arg(4096)->Iterations(5000)->UseRealTime();
BENCHMARK(BM_PairedLatency_Fastdds)->Arg(256)->Arg(4096)->Iterations(5000)->UseRealTime();
BENCHMARK(BM_PairedLatency_CycloneToFastddsEcho)->Arg(256)->Arg(4096)->Iterations(5000)->UseRealTime();
BENCHMARK(BM_PairedLatency_FastddsToCycloneEcho)->Arg(256)->Arg(4096)->Iterations(5000)->UseRealTime();

// The write path alone, in one process, no network: publish one message and have
// the writing participant's own reader deliver it (both vendors deliver local
// samples inside the write, on the writing thread). Plain: envelope write + take.
// Bus: encode, envelope write, take, the local message, checks, counters, peers
// and the handler. One plain and one bus write alternate in the same loop, as in
// BM_PairedLatency_*, and their p50 difference is the bus's CPU per hop without
// the scheduling noise of a round trip between processes.
void write_local_paired(benchmark::State& state, Vendor vendor) {
  const auto bytes = static_cast<std::size_t>(state.range(0));
  std::uint64_t plain_delivered = 0;
  const auto on_sample = [](void* context, std::string_view, std::uint64_t, std::int64_t, const std::uint8_t*,
                            std::size_t) { ++*static_cast<std::uint64_t*>(context); };
  auto endpoint = coopnav::bench::make_plain_endpoint(
      vendor, 226 + static_cast<int>(vendor), std::string(loopback_config_xml(vendor)),
      find_topic(topic::nav_state), on_sample, &plain_delivered);
  const std::string payload = sized_state(bytes, 1).SerializeAsString();
  const auto* data = reinterpret_cast<const std::uint8_t*>(payload.data());
  const std::string me = "ping";
  std::uint64_t plain_seq = 0;

  BusOptions o;
  o.vendor = vendor;
  o.domain = 228 + static_cast<int>(vendor);
  o.vehicle = me;
  Bus bus(o);
  std::uint64_t bus_delivered = 0, bus_written = 0;
  Publisher<coopnav::v1::NavState> pub(bus, topic::nav_state);
  Subscription<coopnav::v1::NavState> sub(
      bus, topic::nav_state, [&](const coopnav::v1::NavState&, const SampleMeta&) { ++bus_delivered; });
  coopnav::v1::NavState msg = sized_state(bytes, bus.now_gps_ns());

  std::vector<double> plain_us, bus_us;
  const auto max_samples = static_cast<std::size_t>(state.max_iterations);
  plain_us.reserve(max_samples);
  bus_us.reserve(max_samples);
  const auto elapsed_us = [](auto t0) {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  };
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    ++plain_seq;
    endpoint->write(me, plain_seq, static_cast<std::int64_t>(plain_seq), data, payload.size());
    plain_us.push_back(elapsed_us(t0));
    t0 = std::chrono::steady_clock::now();
    msg.mutable_header()->set_t_gps_ns(bus.now_gps_ns());
    bus_written += pub.publish(msg) == PublishResult::ok ? 1 : 0;
    bus_us.push_back(elapsed_us(t0));
  }
  const auto [plain_p50, plain_p99] = percentiles(plain_us);
  const auto [bus_p50, bus_p99] = percentiles(bus_us);
  state.counters["plain_p50_us"] = plain_p50;
  state.counters["bus_p50_us"] = bus_p50;
  state.counters["added_p50_us"] = bus_p50 - plain_p50;
  // Both must see every write delivered locally, or the figures time something else.
  state.counters["plain_delivered_fraction"] =
      static_cast<double>(plain_delivered) / static_cast<double>(plain_seq);
  state.counters["bus_delivered_fraction"] =
      bus_written == 0 ? 0.0 : static_cast<double>(bus_delivered) / static_cast<double>(bus_written);
  state.counters["payload_B"] = static_cast<double>(msg.ByteSizeLong());
}

void BM_WriteLocalPaired_Cyclone(benchmark::State& s) { write_local_paired(s, Vendor::cyclone); }
void BM_WriteLocalPaired_Fastdds(benchmark::State& s) { write_local_paired(s, Vendor::fastdds); }
BENCHMARK(BM_WriteLocalPaired_Cyclone)->Arg(256)->Arg(4096)->Iterations(50000);
BENCHMARK(BM_WriteLocalPaired_Fastdds)->Arg(256)->Arg(4096)->Iterations(20000);

// Throughput: one publisher and one reader participant in this process.
template <class Msg>
void throughput(benchmark::State& state, Vendor v, std::string_view topic_name, Msg msg) {
  BusOptions o;
  o.vendor = v;
  o.domain = 220 + static_cast<int>(v) + (topic_name == topic::nav_state ? 2 : 0);
  o.vehicle = "reader";
  Bus reader_bus(o);
  o.vehicle = "writer";
  Bus writer_bus(o);
  std::atomic<std::uint64_t> received{0};
  Subscription<Msg> sub(reader_bus, topic_name, [&](const Msg&, const SampleMeta&) { ++received; });
  Publisher<Msg> pub(writer_bus, topic_name);
  const auto wait_until = std::chrono::steady_clock::now() + 10s;
  while (pub.matched_readers() < 1 && std::chrono::steady_clock::now() < wait_until)
    std::this_thread::sleep_for(5ms);
  std::uint64_t failed = 0;
  for (auto _ : state) {
    msg.mutable_header()->set_t_gps_ns(writer_bus.now_gps_ns());
    failed += pub.publish(msg) == PublishResult::ok ? 0 : 1;
  }
  const auto drain_until = std::chrono::steady_clock::now() + 5s;
  while (received.load() < static_cast<std::uint64_t>(state.iterations()) &&
         std::chrono::steady_clock::now() < drain_until) {
    std::this_thread::sleep_for(1ms);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(received.load()));
  state.counters["received_fraction"] =
      static_cast<double>(received.load()) / static_cast<double>(state.iterations());
  state.counters["payload_B"] = static_cast<double>(msg.ByteSizeLong());
  state.counters["publish_failed"] = static_cast<double>(failed);
}

coopnav::v1::GnssRawEpoch raw_epoch() {
  coopnav::v1::GnssRawEpoch e;
  coopnav::bus::testing::fill_raw_epoch(e, 30, 2, 1);
  return e;
}
coopnav::v1::NavState full_state() {
  coopnav::v1::NavState s = sized_state(0, 1);
  auto* cov = s.mutable_error_covariance();
  cov->Clear();
  cov->set_rows(17);
  cov->set_cols(17);
  for (int i = 0; i < 17 * 17; ++i) cov->add_values(1e-4 * (i + 1));
  for (const char* l : {"dlat", "dlon", "dh", "dvn", "dve", "dvd", "rho_n", "rho_e", "rho_d", "dba_x",
                        "dba_y", "dba_z", "dbg_x", "dbg_y", "dbg_z", "dclk", "dclk_dot"}) {
    s.add_error_state_labels(l);
  }
  return s;
}

void BM_Throughput_GnssRaw_Cyclone(benchmark::State& s) {
  throughput(s, Vendor::cyclone, topic::gnss_raw, raw_epoch());
}
void BM_Throughput_GnssRaw_Fastdds(benchmark::State& s) {
  throughput(s, Vendor::fastdds, topic::gnss_raw, raw_epoch());
}
void BM_Throughput_NavState_Cyclone(benchmark::State& s) {
  throughput(s, Vendor::cyclone, topic::nav_state, full_state());
}
void BM_Throughput_NavState_Fastdds(benchmark::State& s) {
  throughput(s, Vendor::fastdds, topic::nav_state, full_state());
}
BENCHMARK(BM_Throughput_GnssRaw_Cyclone)->Iterations(5000)->UseRealTime();
BENCHMARK(BM_Throughput_GnssRaw_Fastdds)->Iterations(5000)->UseRealTime();
BENCHMARK(BM_Throughput_NavState_Cyclone)->Iterations(5000)->UseRealTime();
BENCHMARK(BM_Throughput_NavState_Fastdds)->Iterations(5000)->UseRealTime();

// Encoding alone (no DDS): the Protobuf share of the figures above.
void BM_Encode_GnssRaw(benchmark::State& state) {
  coopnav::v1::GnssRawEpoch e = raw_epoch();
  std::vector<std::uint8_t> buf(e.ByteSizeLong() + 64);
  for (auto _ : state) {
    const std::size_t n = e.ByteSizeLong();
    e.SerializeWithCachedSizesToArray(buf.data());
    benchmark::DoNotOptimize(n);
  }
  state.counters["payload_B"] = static_cast<double>(e.ByteSizeLong());
}
BENCHMARK(BM_Encode_GnssRaw);

void BM_Decode_GnssRaw(benchmark::State& state) {
  const std::string bytes = raw_epoch().SerializeAsString();
  coopnav::v1::GnssRawEpoch e;
  for (auto _ : state) {
    benchmark::DoNotOptimize(e.ParseFromString(bytes));
  }
}
BENCHMARK(BM_Decode_GnssRaw);

}  // namespace
