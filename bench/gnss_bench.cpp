// GNSS hot paths: one CDGNSS epoch per deputy (engine vs bare RTKLIB rtkpos on
// the same records), the chief's cost with 1..64 deputies, SPP per epoch, and
// UBX decoding throughput. Data: RTKLIB's GEONET pair 0759/3040 (L1+L2, ~8
// GPS satellites) and the u-blox F9P log of ../shared/data.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <vector>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/code_observables.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/gnss/receiver.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/testing/data.hpp"
// RTKLIB's header defines macros such as lock(): after every standard header.
#include "cdgnss_options.hpp"
#include "navigation_data_impl.hpp"
#include "rtklib_convert.hpp"

namespace {

using namespace coopnav::gnss;

struct Geonet {
  RinexObservations chief, deputy;
  NavigationData nav;
  std::size_t epochs = 0;  // paired epochs used (the last ones of the files have no solution)
};

const Geonet* geonet() {
  static const std::unique_ptr<Geonet> data = []() -> std::unique_ptr<Geonet> {
    const auto dir = coopnav::testing::rtklib_test_data_dir();
    const auto b = coopnav::testing::data_file(dir, "rinex/07590920.05o");
    const auto r = coopnav::testing::data_file(dir, "rinex/30400920.05o");
    const auto n = coopnav::testing::data_file(dir, "rinex/07590920.05n");
    if (!b || !r || !n) return nullptr;
    auto g = std::make_unique<Geonet>(Geonet{read_rinex_observations(b->string(), 2),
                                             read_rinex_observations(r->string(), 1),
                                             NavigationData::from_rinex(n->string()), 0});
    g->epochs = std::min<std::size_t>(110, std::min(g->chief.epochs.size(), g->deputy.epochs.size()));
    return g;
  }();
  return data.get();
}

// One epoch per iteration, deputies = state.range(0); a fresh engine each pass
// over the file (time cannot go backwards), rebuilt outside the timed region.
void BM_CdgnssEpoch(benchmark::State& state) {
  const Geonet* g = geonet();
  if (g == nullptr) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  const auto deputies = static_cast<DeputyId>(state.range(0));
  std::size_t solutions = 0;
  CdgnssOptions options;
  options.mode = state.range(1) ? CdgnssMode::moving_base : CdgnssMode::kinematic;
  options.base_ecef_m = g->chief.approx_position_ecef_m;
  auto make = [&] {
    auto e =
        std::make_unique<CdgnssEngine>(g->nav, options, [&solutions](const CdgnssBaseline&) { ++solutions; });
    for (DeputyId id = 0; id < deputies; ++id) e->add_deputy(id);
    return e;
  };
  auto engine = make();
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == g->epochs) {
      state.PauseTiming();
      engine = make();
      i = 0;
      state.ResumeTiming();
    }
    engine->push_chief(g->chief.epochs[i]);
    for (DeputyId id = 0; id < deputies; ++id) engine->push_deputy(id, g->deputy.epochs[i]);
    ++i;
  }
  state.counters["deputies"] = static_cast<double>(deputies);
  state.counters["per_deputy_us"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * deputies,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["solutions"] = static_cast<double>(solutions);
}
BENCHMARK(BM_CdgnssEpoch)
    ->ArgsProduct({{1}, {0, 1}})
    ->ArgNames({"deputies", "moving_base"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CdgnssEpoch)
    ->ArgsProduct({{4, 16, 64}, {1}})
    ->ArgNames({"deputies", "moving_base"})
    ->Unit(benchmark::kMicrosecond);

// The same records through RTKLIB alone: rtkpos on pre-merged rover + base arrays.
void BM_BareRtkpos(benchmark::State& state) {
  const Geonet* g = geonet();
  if (g == nullptr) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  CdgnssOptions options;
  options.mode = state.range(0) ? CdgnssMode::moving_base : CdgnssMode::kinematic;
  options.base_ecef_m = g->chief.approx_position_ecef_m;
  const prcopt_t opt = coopnav::gnss::rtk::cdgnss_prcopt(options);
  std::vector<std::vector<obsd_t>> merged(g->epochs);
  for (std::size_t i = 0; i < g->epochs; ++i) {
    merged[i].resize(2 * MAXOBS);
    const int nu = coopnav::gnss::rtk::to_obsd_epoch(g->deputy.epochs[i], merged[i].data(), MAXOBS);
    const int nr = coopnav::gnss::rtk::to_obsd_epoch(g->chief.epochs[i], merged[i].data() + nu, MAXOBS);
    for (int k = nu; k < nu + nr; ++k) merged[i][static_cast<std::size_t>(k)].rcv = 2;
    merged[i].resize(static_cast<std::size_t>(nu + nr));
  }
  auto rtk = std::make_unique<rtk_t>();
  rtkinit(rtk.get(), &opt);
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == g->epochs) {
      state.PauseTiming();
      rtkfree(rtk.get());
      rtkinit(rtk.get(), &opt);
      i = 0;
      state.ResumeTiming();
    }
    rtkpos(rtk.get(), merged[i].data(), static_cast<int>(merged[i].size()), &g->nav.impl().nav);
    benchmark::DoNotOptimize(rtk->sol.rr[0]);
    ++i;
  }
  rtkfree(rtk.get());
}
BENCHMARK(BM_BareRtkpos)->Arg(0)->Arg(1)->ArgName("moving_base")->Unit(benchmark::kMicrosecond);

void BM_SppEpoch(benchmark::State& state) {
  const Geonet* g = geonet();
  if (g == nullptr) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solve_spp(g->chief.epochs[i], g->nav));
    i = (i + 1) % g->epochs;
  }
}
BENCHMARK(BM_SppEpoch)->Unit(benchmark::kMicrosecond);

void BM_UbxDecode(benchmark::State& state) {
  const auto path = coopnav::testing::data_file(coopnav::testing::shared_data_dir(),
                                                "gnss/instinct_ublox_f9p/Spirent_F9P_static_15min_GE.ubx");
  if (!path) {
    state.SkipWithError("../shared/data/gnss/instinct_ublox_f9p absent");
    return;
  }
  std::ifstream in(*path, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::size_t epochs = 0;
  for (auto _ : state) {
    ReceiverDecoder decoder(ReceiverFormat::ubx);
    decoder.on_epoch([&epochs](const ObservationEpoch&) { ++epochs; });
    decoder.feed(bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["epochs"] = static_cast<double>(epochs) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_UbxDecode)->Unit(benchmark::kMillisecond);

// One receiver's simulated epoch (GPS + Galileo L1/E1, ~15 satellites in view).
void BM_SimulateEpoch(benchmark::State& state) {
  const auto dir =
      coopnav::testing::data_file(coopnav::testing::shared_data_dir(), "gnss/instinct_spirent_rtk");
  if (!dir) {
    state.SkipWithError("../shared/data/gnss/instinct_spirent_rtk absent");
    return;
  }
  const GalileoMessage saved = selected_galileo_message();
  select_galileo_message(GalileoMessage::fnav);
  NavigationData nav = NavigationData::from_rinex(std::vector<std::string>{
      (*dir / "RINEX_GN_Spirent.23N").string(), (*dir / "RINEX_EN_Spirent.23L").string()});
  nav.clamp_galileo_accuracy();
  ObservableSimulator sim(nav, ObservableSimOptions{});
  int rx = sim.add_receiver();
  const Eigen::Vector3d r(4157177.0658, 671230.4766, 4774767.0311);
  GpsTimeNs t = gps_time_from_week_tow(2244, 36030.0);
  std::size_t satellites = 0;
  for (auto _ : state) {
    const ObservationEpoch e = sim.observe(rx, t, r, Eigen::Vector3d::Zero());
    satellites += e.satellites.size();
    t += 10'000'000;
    if (t > gps_time_from_week_tow(2244, 39000.0)) {  // time runs forward per receiver: start a new one
      state.PauseTiming();
      t = gps_time_from_week_tow(2244, 36030.0);
      rx = sim.add_receiver();
      state.ResumeTiming();
    }
  }
  state.counters["satellites"] = static_cast<double>(satellites) / static_cast<double>(state.iterations());
  select_galileo_message(saved);
}
BENCHMARK(BM_SimulateEpoch)->Unit(benchmark::kMicrosecond);

// A real vehicle's pseudoranges for its filter: code observables of one dual-frequency epoch
// (nominal GPS + Galileo, L1 + L2 / E1 + E5b; Arg 1: single band with the Klobuchar model).
void BM_CodeObservablesEpoch(benchmark::State& state) {
  const GpsTimeNs t0 = gps_time_from_week_tow(2244, 43200.0);
  NavigationData nav = make_nominal_constellation(t0, 2.0);
  IonosphereUtc klobuchar;
  klobuchar.ionosphere = {1.118e-8, 2.235e-8, -5.960e-8, -1.192e-7, 9.011e4, 1.638e5, -1.311e5, -4.588e5};
  nav.set_ionosphere_utc(klobuchar);
  ObservableSimOptions o;
  o.second_frequency = state.range(0) == 0;
  ObservableSimulator sim(nav, o);
  const Eigen::Vector3d r(4157177.0658, 671230.4766, 4774767.0311);
  const ObservationEpoch epoch =
      sim.observe(sim.add_receiver(), t0 + 60 * kNsPerSecond, r, Eigen::Vector3d::Zero());
  CodeObservableOptions options;
  options.galileo = true;
  CodeObservableRejects rejects;
  std::size_t out = 0;
  for (auto _ : state) {
    const auto obs = code_observables(epoch, nav, r, options, rejects);
    out += obs.size();
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["satellites"] = static_cast<double>(out) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CodeObservablesEpoch)->Arg(0)->Arg(1)->ArgName("single_band")->Unit(benchmark::kMicrosecond);

}  // namespace
