// The propagation and update paths must not touch the heap: this binary counts every call of
// the global operator new while a warmed-up filter runs its hot loop.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "coopnav/core/frames.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "simulated_flight.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// Every replaceable form (plain, array, aligned, nothrow) is counted; all forward to malloc, which
// the sanitizers intercept, so the count also holds in an ASan/UBSan build.
namespace {
void* counted_alloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* counted_aligned_alloc(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t align = static_cast<std::size_t>(a);
  return std::aligned_alloc(align, (n + align - 1) / align * align);
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = counted_aligned_alloc(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = counted_aligned_alloc(n, a)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace coopnav::estimator {
namespace {

TEST(Allocation, PropagationAndUpdatesDoNotAllocate) {
  test::SimulatedFlight sim(21);
  CooperativeFilter f(sim.config);
  ASSERT_TRUE(f.initialize(sim.initial_estimate, sim.sigmas));
  const Eigen::Vector3d r_rx =
      core::ecef_from_geodetic(sim.truth.lat_rad, sim.truth.lon_rad, sim.truth.height_m);
  std::vector<PseudorangeObs> prs;
  for (int k = 0; k < 12; ++k) {
    const double az = 0.5 * k, el = 0.3 + 0.1 * (k % 6);
    PseudorangeObs o;
    o.sat_id = k;
    o.r_sat_ecef_m =
        r_rx + core::C_en(sim.truth.lat_rad, sim.truth.lon_rad) *
                   Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)) *
                   2.1e7;
    o.pseudorange_m = (o.r_sat_ecef_m - r_rx).norm();
    prs.push_back(o);
  }
  auto run = [&](int steps) {
    for (int k = 1; k <= steps; ++k) {
      f.propagate(sim.step());
      if (k % 20 == 0) {
        f.update_magnetometer_heading(sim.truth.t_gps_ns, sim.magnetic_heading(), sim.sigma_mag_rad);
        f.update_cooperative(sim.cooperative(0));
        f.update_cooperative(sim.cooperative(1));
        CooperativeObs late = sim.cooperative(1);
        late.t_gps_ns -= 100'000'000;  // delayed: restore, fuse, re-propagate
        f.update_cooperative(late);
      }
      if (k % 200 == 0) {
        f.update_position_velocity(sim.position_velocity());
        f.update_pseudoranges(sim.truth.t_gps_ns, prs);
        f.update_zero_velocity(sim.truth.t_gps_ns, 1.0);
      }
    }
  };
  run(400);  // warm-up: first sight of each deputy allocates its statistics entry
  // The simulator itself allocates nothing per step either (fixed-size Eigen types, SSO ids).
  const long before = g_allocations.load();
  run(2000);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(f.counters(Source::cooperative).fused, 100u);
  EXPECT_GT(f.counters(Source::cooperative).delayed, 50u);
}

}  // namespace
}  // namespace coopnav::estimator
