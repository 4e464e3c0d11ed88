// One measurement-level run of a paper case (300 s, 200 Hz IMU, two deputies):
// sensor generation alone, and sensors plus the cooperative and non-cooperative filters; and the
// same run with the 8-deputy formation (sim/scenarios/formations/).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <optional>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/data_dir.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"
#include "coopnav/testing/data.hpp"

namespace {

struct Fixture {
  coopnav::sim::Scenario scenario;
  std::optional<coopnav::gnss::NavigationData> nav;
  explicit Fixture(const char* scenario_file = "sim/scenarios/paper/mu0_dchi70_r100.yaml") {
    const auto src = coopnav::testing::source_dir();
    scenario = coopnav::sim::load_scenario((src / scenario_file).string());
    const auto nav_path = coopnav::sim::resolve_nav_file(scenario.gnss.nav_file);
    if (std::filesystem::exists(nav_path)) nav = coopnav::gnss::NavigationData::from_rinex(nav_path);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_SensorStreams300s(benchmark::State& state) {
  const Fixture& f = fixture();
  if (!f.nav) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  std::uint64_t seed = 1;
  for (auto _ : state)
    benchmark::DoNotOptimize(coopnav::sim::simulate_chief_sensors(f.scenario, *f.nav, seed++));
}
BENCHMARK(BM_SensorStreams300s)->Unit(benchmark::kMillisecond);

void BM_MeasurementLevelRun300s(benchmark::State& state) {
  const Fixture& f = fixture();
  if (!f.nav) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  std::uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(coopnav::sim::run_once(f.scenario, *f.nav, seed++, {}));
}
BENCHMARK(BM_MeasurementLevelRun300s)->Unit(benchmark::kMillisecond);

void BM_MeasurementLevelRun300s8Deputies(benchmark::State& state) {
  static const Fixture f("sim/scenarios/formations/mu0_dchi70_r100_8deputies.yaml");
  if (!f.nav) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  std::uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(coopnav::sim::run_once(f.scenario, *f.nav, seed++, {}));
}
BENCHMARK(BM_MeasurementLevelRun300s8Deputies)->Unit(benchmark::kMillisecond);

}  // namespace
