// Kernels the hot paths call at every step: normal gravity (every IMU sample)
// and broadcast satellite state (every satellite of every GNSS epoch).
#include <benchmark/benchmark.h>

#include <cstdio>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/testing/data.hpp"

namespace {

void BM_NormalGravity(benchmark::State& state) {
  double lat = coopnav::core::deg_to_rad(40.8);
  for (auto _ : state) {
    benchmark::DoNotOptimize(coopnav::estimator::earth::gravity_ned_mps2(lat, 20.0));
    lat += 1e-9;
  }
}
BENCHMARK(BM_NormalGravity);

void BM_BroadcastSatelliteState(benchmark::State& state) {
  const auto path =
      coopnav::testing::data_file(coopnav::testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  if (!path) {
    state.SkipWithError("RTKLIB test data absent: run scripts/setup");
    return;
  }
  const auto nav = coopnav::gnss::NavigationData::from_rinex(path->string());
  auto t = coopnav::gnss::gps_time_from_week_tow(1316, 525600.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(nav.satellite_state({coopnav::gnss::Constellation::gps, 1}, t));
    t += 1'000'000;
  }
}
BENCHMARK(BM_BroadcastSatelliteState);

}  // namespace
