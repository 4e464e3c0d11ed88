// The MCAP writer's throughput (messages/s and MB/s of payload) on coopnav messages: IMU
// samples (the most frequent) and raw GNSS epochs (30 satellites x 2 signals, the largest),
// zstd and uncompressed chunks, written to a file in the temporary directory; and the recorder
// as `coopnav record` runs it: a sample published on the in-process bus, queued, and written; and a
// whole swarm's traffic at its nominal rates with 16 and 64 deputies.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/services/record/mcap_writer.hpp"
#include "coopnav/services/record/recorder.hpp"
#include "coopnav/services/record/schemas.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "support/sample_messages.hpp"

namespace {

using namespace coopnav;

std::string bench_path() {
  return (std::filesystem::temp_directory_path() / ("bench_record_" + std::to_string(::getpid()) + ".mcap"))
      .string();
}

// Different messages (more than a chunk holds), as a live stream has: measurement noise on every double, so
// that zstd meets the entropy of real data rather than one message repeated.
std::vector<std::string> payloads(bool raw_epoch) {
  std::vector<std::string> out;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = raw_epoch ? 256 : 8192;  // more than one chunk holds
  for (int i = 0; i < n; ++i) {
    const std::int64_t stamp = 1'400'000'000'000'000'000LL + i * 5'000'000LL;
    if (raw_epoch) {
      v1::GnssRawEpoch e;
      bus::testing::fill_raw_epoch(e, 30, 2, stamp);
      for (auto& sat : *e.mutable_satellites()) {
        for (auto& sig : *sat.mutable_signals()) {
          sig.set_pseudorange_m(sig.pseudorange_m() + 3.0 * noise(rng));
          sig.set_carrier_phase_cycles(sig.carrier_phase_cycles() + 0.01 * noise(rng));
          sig.set_doppler_hz(sig.doppler_hz() + 0.1 * noise(rng));
          sig.set_cn0_dbhz(42.0 + noise(rng));
        }
      }
      out.push_back(e.SerializeAsString());
    } else {
      out.push_back(bus::testing::sample_for_topic(bus::topic::imu, static_cast<std::uint64_t>(i) + 1, stamp)
                        ->SerializeAsString());
    }
  }
  return out;
}

// Arguments: 0 IMU sample / 1 raw epoch; 0 zstd / 1 no compression.
void BM_WriterThroughput(benchmark::State& state) {
  const bool raw = state.range(0) == 1;
  const std::vector<std::string> messages = payloads(raw);
  const std::string path = bench_path();
  record::WriterOptions o;
  o.compression = state.range(1) == 0 ? record::Compression::zstd : record::Compression::none;
  std::uint64_t n = 0, bytes = 0;
  {
    record::McapWriter w(path, o);
    const std::string type = raw ? "coopnav.v1.GnssRawEpoch" : "coopnav.v1.ImuSample";
    const std::uint16_t ch = w.add_channel(w.add_schema(type, "protobuf", record::file_descriptor_set(type)),
                                           raw ? "coopnav/gnss/raw" : "coopnav/imu", "protobuf",
                                           {{"vehicle", "chief"}, {"subject", ""}});
    for (auto _ : state) {
      const std::string& m = messages[n % messages.size()];
      ++n;
      w.write(ch, static_cast<std::uint32_t>(n), n * 5'000'000, n * 5'000'000, m.data(), m.size());
      bytes += m.size();
    }
    w.close();
    state.counters["file_bytes_per_msg"] = static_cast<double>(w.stats().file_bytes) / static_cast<double>(n);
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(static_cast<std::int64_t>(n));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  state.counters["payload_bytes"] =
      static_cast<double>(bytes) / static_cast<double>(std::max<std::uint64_t>(n, 1));
}
BENCHMARK(BM_WriterThroughput)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMicrosecond);

// The recorder's path: publish on the in-process bus (the handler serializes and queues it),
// poll() every 256 samples writes them (zstd).
void BM_RecorderImu(benchmark::State& state) {
  bus::StepClock clock(1'400'000'000'000'000'000LL);
  auto opts = [&](const std::string& v) {
    bus::BusOptions o;
    o.vendor = bus::Vendor::inproc;
    o.domain = 77;
    o.vehicle = v;
    o.now_gps_ns = clock.source();
    return o;
  };
  const std::string path = bench_path();
  std::uint64_t n = 0, bytes = 0;
  {
    bus::Bus rec_bus(opts("recorder")), chief(opts("chief"));
    record::McapWriter w(path);
    record::Recorder recorder(rec_bus, w, {{std::string(bus::topic::imu)}});
    bus::Publisher<v1::ImuSample> pub(chief, bus::topic::imu);
    auto sample = bus::testing::sample_for_topic(bus::topic::imu, 3, clock.now_gps_ns());
    auto& imu = static_cast<v1::ImuSample&>(*sample);
    for (auto _ : state) {
      clock.advance_by(5'000'000);
      imu.mutable_header()->set_t_gps_ns(clock.now_gps_ns());
      pub.publish(imu);
      if (++n % 256 == 0) recorder.poll();
    }
    recorder.poll();
    w.close();
    bytes = w.stats().message_bytes;
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(static_cast<std::int64_t>(n));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_RecorderImu)->Unit(benchmark::kMicrosecond);

// One vehicle's stream of one topic: a filled message, restamped and published.
template <class Msg>
struct Stream {
  Stream(const bus::Bus& b, std::string_view topic, std::int64_t t_ns)
      : pub(b, topic), msg(bus::testing::sample_for_topic(topic, 5, t_ns)) {}
  void publish(std::int64_t t_ns, std::string_view subject = {}) {
    auto& typed = static_cast<Msg&>(*msg);
    typed.mutable_header()->set_t_gps_ns(t_ns);
    pub.publish(typed, subject);
  }
  bus::Publisher<Msg> pub;
  std::unique_ptr<google::protobuf::Message> msg;
};

struct SwarmVehicle {
  SwarmVehicle(const bus::BusOptions& o, std::int64_t t_ns)
      : bus(std::make_unique<bus::Bus>(o)),
        raw(*bus, bus::topic::gnss_raw, t_ns),
        fix(*bus, bus::topic::gnss_fix, t_ns),
        status(*bus, bus::topic::vehicle_status, t_ns) {
    bus::testing::fill_raw_epoch(*raw.msg, 12, 2, t_ns);  // 12 satellites in view, L1 + L2
  }
  std::unique_ptr<bus::Bus> bus;
  Stream<v1::GnssRawEpoch> raw;
  Stream<v1::GnssFix> fix;
  Stream<v1::VehicleStatus> status;
};

// The recorder at a swarm's nominal rates (the scenarios': chief IMU 200 Hz, magnetometer 10 Hz,
// nav/state 2 Hz, one CDGNSS baseline and one camera LOS per deputy at 1 Hz; gnss/raw (12
// satellites x 2 signals) and gnss/fix at 1 Hz and one vehicle/status per service at 1 Hz on every
// vehicle), N deputies, each vehicle its own in-process participant. One iteration is one flight
// second, published, queued and written (zstd), flushed once as `coopnav record` does each second:
// the time per iteration over 1 s is the share of one core the recorder path needs (the
// publishers' serialization included, DDS excluded).
void BM_RecorderSwarmSecond(benchmark::State& state) {
  const int deputies = static_cast<int>(state.range(0));
  bus::StepClock clock(1'400'000'000'000'000'000LL);
  auto opts = [&](const std::string& v) {
    bus::BusOptions o;
    o.vendor = bus::Vendor::inproc;
    o.domain = 78;
    o.vehicle = v;
    o.now_gps_ns = clock.source();
    return o;
  };
  const std::string path = bench_path();
  const std::int64_t t0_ns = clock.now_gps_ns();
  std::uint64_t messages = 0, bytes = 0, file_bytes = 0;
  {
    bus::Bus rec_bus(opts("recorder"));
    record::McapWriter w(path);
    record::Recorder recorder(rec_bus, w);
    SwarmVehicle chief(opts("chief"), t0_ns);
    Stream<v1::ImuSample> imu(*chief.bus, bus::topic::imu, t0_ns);
    Stream<v1::MagSample> mag(*chief.bus, bus::topic::mag, t0_ns);
    Stream<v1::NavState> nav(*chief.bus, bus::topic::nav_state, t0_ns);
    Stream<v1::CdgnssBaseline> baseline(*chief.bus, bus::topic::cdgnss_baseline, t0_ns);
    Stream<v1::VisionLos> los(*chief.bus, bus::topic::vision_los, t0_ns);
    std::vector<std::unique_ptr<SwarmVehicle>> others;
    std::vector<std::string> ids;
    for (int j = 1; j <= deputies; ++j) {
      ids.push_back("deputy" + std::to_string(j));
      others.push_back(std::make_unique<SwarmVehicle>(opts(ids.back()), t0_ns));
    }
    for (auto _ : state) {
      for (int k = 0; k < 200; ++k) {  // 5 ms steps
        clock.advance_by(5'000'000);
        const std::int64_t t = clock.now_gps_ns();
        imu.publish(t);
        if (k % 20 == 0) mag.publish(t);
        if (k % 100 == 0) nav.publish(t);
        if (k != 0) continue;
        chief.raw.publish(t);
        chief.fix.publish(t);
        for (const char* service : {"sensors", "gnss", "vision", "estimator"})
          chief.status.publish(t, service);
        for (std::size_t j = 0; j < others.size(); ++j) {
          others[j]->raw.publish(t);
          others[j]->fix.publish(t);
          others[j]->status.publish(t, "gnss");
          baseline.publish(t, ids[j]);
          los.publish(t, ids[j]);
        }
      }
      recorder.poll();
      recorder.flush();
    }
    w.close();
    messages = w.stats().messages;
    bytes = w.stats().message_bytes;
    file_bytes = w.stats().file_bytes;
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(static_cast<std::int64_t>(messages));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
  const double seconds = static_cast<double>(std::max<std::int64_t>(state.iterations(), 1));
  state.counters["msgs_per_flight_s"] = static_cast<double>(messages) / seconds;
  state.counters["file_kB_per_flight_s"] = static_cast<double>(file_bytes) / seconds / 1e3;
}
BENCHMARK(BM_RecorderSwarmSecond)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond);

}  // namespace
