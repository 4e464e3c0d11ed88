// The live swarm under load, every service its own process on loopback (Cyclone DDS).
// EndToEndLatency: a chief and two deputies; per deputy epoch the wall time from the deputy
// publishing its raw observables (gnss/raw), to the chief publishing the engine's baseline
// (cdgnss/baseline), to the estimator fusing the cooperative measurement (baseline + camera
// LOS); p50 / p99 in wall milliseconds, from the services' --trace lines.
// ChiefCpu/N: N deputies on one chief; CPU of the chief's four services together (sensors,
// gnss + CDGNSS engine, vision, estimator) per second of simulated flight, measured from
// /proc between t = 10 s and the end of the flight (start-up excluded).
// Recording/N: the recorder beside that swarm (below).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/testing/processes.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::ProcessGroup;

const std::string kCoopnav = COOPNAV_EXE;
const std::string kSource = COOPNAV_SOURCE_DIR;

std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double cpu_s(pid_t pid) {  // utime + stime of a running process
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(f, line);
  const auto close = line.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream in(line.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; in >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) {
      stime = std::stod(field);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

struct Run {
  ProcessGroup group;
  std::string scenario, clock;
  int domain;
  double rate, duration_s;
  std::int64_t anchor_ns;
  Run(std::string sc, int dom, double r, double d, double lead_s)
      : scenario(std::move(sc)), domain(dom), rate(r), duration_s(d) {
    anchor_ns = unix_now_ns() + static_cast<std::int64_t>(lead_s * 1e9);
    char buf[64];
    std::snprintf(buf, sizeof buf, "sim:scenario:%g:%lld", rate, static_cast<long long>(anchor_ns));
    clock = buf;
  }
  ChildProcess& start(const std::string& service, const std::string& vehicle,
                      std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{
        kCoopnav,     service,  "--vehicle", vehicle, "--domain",   std::to_string(domain),
        "--scenario", scenario, "--clock",   clock,   "--duration", std::to_string(duration_s)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return group.start(argv, vehicle + "/" + service);
  }
  void wait_until_sim(double t_s) const {
    const std::int64_t d = anchor_ns + static_cast<std::int64_t>(t_s / rate * 1e9) - unix_now_ns();
    if (d > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(d));
  }
};

// "trace KIND ID EPOCH_MS WALL_NS" lines -> (ID, EPOCH_MS) -> WALL_NS
std::map<std::pair<std::string, long long>, long long> traces(const ChildProcess& p,
                                                              const std::string& kind) {
  std::map<std::pair<std::string, long long>, long long> out;
  for (const std::string& l : p.lines()) {
    if (l.rfind("trace " + kind + " ", 0) != 0) continue;
    char id[64];
    long long epoch = 0, wall = 0;
    if (std::sscanf(l.c_str() + 7 + kind.size(), "%63s %lld %lld", id, &epoch, &wall) == 3)
      out.emplace(std::make_pair(id, epoch), wall);
  }
  return out;
}

void EndToEndLatency(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0));
  std::vector<double> to_baseline_ms, to_fused_ms;
  for (auto _ : state) {
    const double duration_s = 25.0 * rate;  // 25 wall seconds
    Run run(kSource + "/sim/scenarios/paper/mu0_dchi70_r100.yaml", 186, rate, duration_s, 4.0);
    auto& sensors = run.start("sensors", "chief");
    auto& gnss = run.start("gnss", "chief", {"--cdgnss", "--trace"});
    auto& vision = run.start("vision", "chief");
    auto& estimator = run.start("estimator", "chief", {"--trace"});
    auto& d1 = run.start("gnss", "deputy1", {"--trace"});
    auto& d2 = run.start("gnss", "deputy2", {"--trace"});
    const auto wall = std::chrono::seconds(static_cast<int>(duration_s / rate) + 30);
    for (ChildProcess* p : {&sensors, &gnss, &vision, &d1, &d2, &estimator}) p->wait_exit(wall);
    auto raw = traces(d1, "raw");
    raw.merge(traces(d2, "raw"));
    const auto base = traces(gnss, "baseline");
    const auto fused = traces(estimator, "fused");
    for (const auto& [key, t_raw] : raw) {
      const auto b = base.find(key);
      if (b != base.end()) to_baseline_ms.push_back(static_cast<double>(b->second - t_raw) * 1e-6);
      const auto f = fused.find(key);
      if (f != fused.end()) to_fused_ms.push_back(static_cast<double>(f->second - t_raw) * 1e-6);
    }
  }
  state.counters["raw_to_baseline_p50_ms"] = percentile(to_baseline_ms, 0.5);
  state.counters["raw_to_baseline_p99_ms"] = percentile(to_baseline_ms, 0.99);
  state.counters["raw_to_fused_p50_ms"] = percentile(to_fused_ms, 0.5);
  state.counters["raw_to_fused_p99_ms"] = percentile(to_fused_ms, 0.99);
  state.counters["epochs"] = static_cast<double>(to_fused_ms.size());
}
BENCHMARK(EndToEndLatency)->Arg(1)->Arg(4)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void ChiefCpu(benchmark::State& state) {
  const int deputies = static_cast<int>(state.range(0));
  constexpr double kRate = 4.0, kDuration_s = 50.0, kFrom_s = 10.0;
  double chief_cpu_per_s = 0.0, deputy_cpu_per_s = 0.0;
  for (auto _ : state) {
    Run run(kSource + "/sim/scenarios/swarm/sixteen_deputies.yaml", 187, kRate, kDuration_s,
            3.0 + 0.3 * deputies);
    std::vector<ChildProcess*> chief{&run.start("sensors", "chief"),
                                     &run.start("gnss", "chief", {"--cdgnss"}), &run.start("vision", "chief"),
                                     &run.start("estimator", "chief")};
    std::vector<ChildProcess*> others;
    for (int j = 1; j <= deputies; ++j) others.push_back(&run.start("gnss", "deputy" + std::to_string(j)));
    run.wait_until_sim(kFrom_s);
    double c0 = 0, d0 = 0;
    for (auto* p : chief) c0 += cpu_s(p->pid());
    for (auto* p : others) d0 += cpu_s(p->pid());
    run.wait_until_sim(kDuration_s - 0.5);
    double c1 = 0, d1 = 0;
    for (auto* p : chief) c1 += cpu_s(p->pid());
    for (auto* p : others) d1 += cpu_s(p->pid());
    const double flight_s = kDuration_s - 0.5 - kFrom_s;
    chief_cpu_per_s = (c1 - c0) / flight_s;
    deputy_cpu_per_s = (d1 - d0) / flight_s / deputies;
    for (auto* p : chief) p->wait_exit(30s);
    for (auto* p : others) p->wait_exit(30s);
    const std::size_t engines = chief[1]->count_lines("engine created for ");
    if (engines != static_cast<std::size_t>(deputies)) state.SkipWithError("not every deputy got an engine");
  }
  state.counters["chief_cpu_s_per_flight_s"] = chief_cpu_per_s;
  state.counters["deputy_cpu_s_per_flight_s"] = deputy_cpu_per_s;
}
BENCHMARK(ChiefCpu)->Arg(1)->Arg(4)->Arg(16)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// Recording/N: `coopnav record` (every topic, zstd, flushed each wall second) beside a live swarm of
// N deputies (the 16-deputy scenario, the chief's four services, at 4x): messages and file bytes
// per second of flight, the recorder's CPU per second of flight (from /proc, t = 10 s to the
// end), and its record-to-disk latency (arrival to the flush that handed the bytes to the system).
void Recording(benchmark::State& state) {
  const int deputies = static_cast<int>(state.range(0));
  constexpr double kRate = 4.0, kDuration_s = 50.0, kFrom_s = 10.0;
  const std::string file = "/tmp/bench_swarm_recording_" + std::to_string(::getpid()) + ".mcap";
  double cpu_per_s = 0, messages = 0, file_bytes = 0, p50 = 0, p99 = 0, max = 0;
  for (auto _ : state) {
    Run run(kSource + "/sim/scenarios/swarm/sixteen_deputies.yaml", 188, kRate, kDuration_s,
            3.0 + 0.3 * deputies);
    ChildProcess& recorder = run.group.start(
        {kCoopnav, "record", "--out", file, "--domain", std::to_string(run.domain), "--scenario",
         run.scenario, "--clock", run.clock, "--until", std::to_string(kDuration_s)},
        "recorder");
    std::vector<ChildProcess*> all{&run.start("sensors", "chief"), &run.start("gnss", "chief", {"--cdgnss"}),
                                   &run.start("vision", "chief"), &run.start("estimator", "chief")};
    for (int j = 1; j <= deputies; ++j) all.push_back(&run.start("gnss", "deputy" + std::to_string(j)));
    run.wait_until_sim(kFrom_s);
    const double c0 = cpu_s(recorder.pid());
    run.wait_until_sim(kDuration_s - 0.5);
    cpu_per_s = (cpu_s(recorder.pid()) - c0) / (kDuration_s - 0.5 - kFrom_s);
    for (auto* p : all) p->wait_exit(30s);
    if (recorder.wait_exit(30s) != 0) state.SkipWithError("the recorder failed");
    unsigned long long n = 0, chunks = 0, bytes = 0;
    const auto wrote = recorder.wait_for_line("record: wrote ", 1s);
    if (!wrote || std::sscanf(wrote->c_str() + wrote->find("wrote "),
                              "wrote %llu messages in %llu chunks, %llu", &n, &chunks, &bytes) != 3)
      state.SkipWithError("no 'record: wrote' line");
    const auto latency = recorder.wait_for_line("record-to-disk latency", 1s);
    if (!latency || std::sscanf(latency->c_str() + latency->find("p50"), "p50 %lf ms, p99 %lf ms, max %lf",
                                &p50, &p99, &max) != 3)
      state.SkipWithError("no latency line");
    messages = static_cast<double>(n) / kDuration_s;
    file_bytes = static_cast<double>(bytes) / kDuration_s;
  }
  std::remove(file.c_str());
  state.counters["msgs_per_flight_s"] = messages;
  state.counters["file_kB_per_flight_s"] = file_bytes / 1e3;
  state.counters["recorder_cpu_s_per_flight_s"] = cpu_per_s;
  state.counters["disk_latency_p50_ms"] = p50;
  state.counters["disk_latency_p99_ms"] = p99;
  state.counters["disk_latency_max_ms"] = max;
}
BENCHMARK(Recording)->Arg(16)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
