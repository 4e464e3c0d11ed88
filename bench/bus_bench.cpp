// The bus's hot paths: encode + publish + receive + decode latency against an
// echo process (bus_probe echo), per backend and mixed, and the throughput of
// gnss/raw epochs and nav/state samples. One-way latency = round trip / 2.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <condition_variable>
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

void round_trip(benchmark::State& state, Vendor mine, Vendor echo_vendor) {
  const auto bytes = static_cast<std::size_t>(state.range(0));
  const int domain = 210 + 2 * static_cast<int>(mine) + static_cast<int>(echo_vendor);
  coopnav::testing::ProcessGroup group;
  auto& echo = group.start({COOPNAV_BUS_PROBE, "echo", "--dds", std::string(to_string(echo_vendor)), "--domain",
                            std::to_string(domain), "--vehicle", "echo", "--topic", std::string(topic::nav_state),
                            "--from", "ping"});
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
  while ((pub.matched_readers() < 2 || sub.matched_writers() < 2) && std::chrono::steady_clock::now() < wait_until) {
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
  std::vector<double> one_way_us;
  one_way_us.reserve(100000);
  std::int64_t lost = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    lost += send_and_wait(msg) ? 0 : 1;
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
  state.counters["payload_B"] = static_cast<double>(msg.ByteSizeLong());
  state.counters["lost"] = static_cast<double>(lost);
}

void BM_Latency_Cyclone(benchmark::State& s) { round_trip(s, Vendor::cyclone, Vendor::cyclone); }
void BM_Latency_Fastdds(benchmark::State& s) { round_trip(s, Vendor::fastdds, Vendor::fastdds); }
void BM_Latency_CycloneToFastddsEcho(benchmark::State& s) { round_trip(s, Vendor::cyclone, Vendor::fastdds); }
void BM_Latency_FastddsToCycloneEcho(benchmark::State& s) { round_trip(s, Vendor::fastdds, Vendor::cyclone); }
BENCHMARK(BM_Latency_Cyclone)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_Latency_Fastdds)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_Latency_CycloneToFastddsEcho)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();
BENCHMARK(BM_Latency_FastddsToCycloneEcho)->Arg(256)->Arg(4096)->Iterations(2000)->UseRealTime();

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
  while (pub.matched_readers() < 1 && std::chrono::steady_clock::now() < wait_until) std::this_thread::sleep_for(5ms);
  std::uint64_t failed = 0;
  for (auto _ : state) {
    msg.mutable_header()->set_t_gps_ns(writer_bus.now_gps_ns());
    failed += pub.publish(msg) == PublishResult::ok ? 0 : 1;
  }
  const auto drain_until = std::chrono::steady_clock::now() + 5s;
  while (received.load() < static_cast<std::uint64_t>(state.iterations()) && std::chrono::steady_clock::now() < drain_until) {
    std::this_thread::sleep_for(1ms);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(received.load()));
  state.counters["received_fraction"] = static_cast<double>(received.load()) / static_cast<double>(state.iterations());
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
  for (const char* l : {"dlat", "dlon", "dh", "dvn", "dve", "dvd", "rho_n", "rho_e", "rho_d", "dba_x", "dba_y", "dba_z",
                        "dbg_x", "dbg_y", "dbg_z", "dclk", "dclk_dot"}) {
    s.add_error_state_labels(l);
  }
  return s;
}

void BM_Throughput_GnssRaw_Cyclone(benchmark::State& s) { throughput(s, Vendor::cyclone, topic::gnss_raw, raw_epoch()); }
void BM_Throughput_GnssRaw_Fastdds(benchmark::State& s) { throughput(s, Vendor::fastdds, topic::gnss_raw, raw_epoch()); }
void BM_Throughput_NavState_Cyclone(benchmark::State& s) { throughput(s, Vendor::cyclone, topic::nav_state, full_state()); }
void BM_Throughput_NavState_Fastdds(benchmark::State& s) { throughput(s, Vendor::fastdds, topic::nav_state, full_state()); }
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
