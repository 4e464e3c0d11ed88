// Hot paths of the cooperative filter: one IMU step (mechanization + covariance), one
// cooperative update per deputy, a 20-satellite pseudorange update, and a full 300 s batch
// run at 200 Hz with two deputies at 10 Hz, magnetometer at 10 Hz and GNSS at 1 Hz.
#include <benchmark/benchmark.h>

#include <vector>

#include "coopnav/core/frames.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "simulated_flight.hpp"

namespace {

using namespace coopnav::estimator;

std::vector<ImuSample> imu_samples(test::SimulatedFlight& sim, int n) {
  std::vector<ImuSample> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) v.push_back(sim.step());
  return v;
}

void BM_ImuStep(benchmark::State& state) {
  test::SimulatedFlight sim(1);
  std::vector<ImuSample> samples = imu_samples(sim, 2000);
  CooperativeFilter f(sim.config);
  f.initialize(sim.initial_estimate, sim.sigmas);
  std::int64_t offset = 0;
  const std::int64_t span =
      samples.back().t_gps_ns - samples.front().t_gps_ns + test::SimulatedFlight::kImuStepNs;
  std::size_t i = 0;
  for (auto _ : state) {
    ImuSample s = samples[i];
    s.t_gps_ns += offset;
    benchmark::DoNotOptimize(f.propagate(s));
    if (++i == samples.size()) i = 0, offset += span;
  }
}
BENCHMARK(BM_ImuStep);

void BM_CooperativeUpdatePerDeputy(benchmark::State& state) {
  test::SimulatedFlight sim(2);
  sim.config.gate_enabled = false;  // always the full update path
  CooperativeFilter f(sim.config);
  f.initialize(sim.initial_estimate, sim.sigmas);
  f.propagate(sim.step());
  const CooperativeObs o = sim.cooperative(0);
  for (auto _ : state) benchmark::DoNotOptimize(f.update_cooperative(o));
}
BENCHMARK(BM_CooperativeUpdatePerDeputy);

void BM_PseudorangeUpdate20Satellites(benchmark::State& state) {
  test::SimulatedFlight sim(3);
  sim.config.gate_enabled = false;
  CooperativeFilter f(sim.config);
  f.initialize(sim.initial_estimate, sim.sigmas);
  f.propagate(sim.step());
  const NavState& x = sim.truth;
  const Eigen::Vector3d r_rx = coopnav::core::ecef_from_geodetic(x.lat_rad, x.lon_rad, x.height_m);
  std::vector<PseudorangeObs> obs;
  for (int k = 0; k < 20; ++k) {
    const double az = 0.31 * k, el = 0.25 + 1.2 * (k % 5) / 5.0;
    const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
    PseudorangeObs o;
    o.sat_id = k + 1;
    o.r_sat_ecef_m = r_rx + coopnav::core::C_en(x.lat_rad, x.lon_rad) * dir * 2.1e7;
    o.pseudorange_m = 2.1e7;
    obs.push_back(o);
  }
  for (auto _ : state) benchmark::DoNotOptimize(f.update_pseudoranges(sim.truth.t_gps_ns, obs));
}
BENCHMARK(BM_PseudorangeUpdate20Satellites);

// The paper's run: 300 s at 200 Hz (60 000 IMU steps), 2 deputies and the magnetometer at 10 Hz,
// GNSS position/velocity at 1 Hz. Inputs are generated before timing.
void BM_Batch300s(benchmark::State& state) {
  test::SimulatedFlight sim(4);
  struct Step {
    ImuSample imu;
    double mag = 0.0;
    CooperativeObs c0, c1;
    PositionVelocityObs pv;
  };
  std::vector<Step> steps(60000);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    steps[k].imu = sim.step();
    if ((k + 1) % 20 == 0) {
      steps[k].mag = sim.magnetic_heading();
      steps[k].c0 = sim.cooperative(0);
      steps[k].c1 = sim.cooperative(1);
    }
    if ((k + 1) % 200 == 0) steps[k].pv = sim.position_velocity();
  }
  for (auto _ : state) {
    CooperativeFilter f(sim.config);
    f.initialize(sim.initial_estimate, sim.sigmas);
    for (std::size_t k = 0; k < steps.size(); ++k) {
      f.propagate(steps[k].imu);
      if ((k + 1) % 20 == 0) {
        f.update_magnetometer_heading(steps[k].imu.t_gps_ns, steps[k].mag, sim.sigma_mag_rad);
        f.update_cooperative(steps[k].c0);
        f.update_cooperative(steps[k].c1);
      }
      if ((k + 1) % 200 == 0) f.update_position_velocity(steps[k].pv);
    }
    benchmark::DoNotOptimize(f.state());
  }
}
BENCHMARK(BM_Batch300s)->Unit(benchmark::kMillisecond);

}  // namespace
