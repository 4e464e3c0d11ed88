#include "coopnav/sim/formation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "coopnav/core/units.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;

TEST(Formation, TwoDeputiesStraddleTheForwardAxis) {
  // Chief nose east, mu = 0, chi = 0, delta-chi = 70 deg, r = 100 m.
  const auto d = deputy_offsets_ned_m({100.0, 0.0, 0.0, 70.0 * kDeg_rad}, 90.0 * kDeg_rad, 2);
  ASSERT_EQ(d.size(), 2u);
  for (const auto& r : d) {
    EXPECT_NEAR(r.norm(), 100.0, 1e-9);
    EXPECT_NEAR(r.z(), 0.0, 1e-9);
    EXPECT_GT(r.y(), 0.0);  // both ahead (east)
  }
  EXPECT_NEAR(std::acos(d[0].normalized().dot(d[1].normalized())), 70.0 * kDeg_rad, 1e-12);
  EXPECT_NEAR(d[0].x(), -d[1].x(), 1e-9);  // symmetric about the forward axis
}

TEST(Formation, ElevationPutsDeputyAbove) {
  const auto d = deputy_offsets_ned_m({40.0, 60.0 * kDeg_rad, 0.0, 0.0}, 0.0, 1);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].z(), -40.0 * std::sin(60.0 * kDeg_rad), 1e-9);  // up is negative down
  EXPECT_NEAR(d[0].x(), 40.0 * std::cos(60.0 * kDeg_rad), 1e-9);
}

TEST(Formation, NDeputiesSpreadEvenlyOverTheSeparation) {
  // Chief nose east, chi = 10 deg, delta-chi = 70 deg, mu = 20 deg, r = 40 m.
  const double psi = 90.0 * kDeg_rad, chi = 10.0 * kDeg_rad, dchi = 70.0 * kDeg_rad, mu = 20.0 * kDeg_rad;
  for (const int n : {3, 4, 8}) {
    const auto d = deputy_offsets_ned_m({40.0, mu, chi, dchi}, psi, n);
    ASSERT_EQ(d.size(), static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      const auto& r = d[static_cast<std::size_t>(j)];
      EXPECT_NEAR(r.norm(), 40.0, 1e-9);
      EXPECT_NEAR(-r.z(), 40.0 * std::sin(mu), 1e-9);
      // bearing clockwise from north, seen from above
      const double bearing = std::atan2(r.y(), r.x());
      const double expected = psi + chi + (static_cast<double>(j) / (n - 1) - 0.5) * dchi;
      EXPECT_NEAR(bearing, expected, 1e-12) << n << " deputies, slot " << j;
    }
    // The outermost are delta-chi apart in bearing, neighbours delta-chi / (N - 1).
    const auto bearing = [&](std::size_t j) { return std::atan2(d[j].y(), d[j].x()); };
    EXPECT_NEAR(bearing(static_cast<std::size_t>(n - 1)) - bearing(0), dchi, 1e-12);
    EXPECT_NEAR(bearing(1) - bearing(0), dchi / (n - 1), 1e-12);
  }
  // Two deputies keep the paper's -/+ delta-chi/2 exactly (the Table 2 cases, bit for bit).
  const auto two = deputy_offsets_ned_m({100.0, 0.0, 0.0, dchi}, psi, 2);
  const double h0 = psi - 0.5 * dchi, h1 = psi + 0.5 * dchi;
  EXPECT_EQ(two[0].x(), 100.0 * std::cos(h0));
  EXPECT_EQ(two[1].y(), 100.0 * std::sin(h1));
  EXPECT_TRUE(deputy_offsets_ned_m({100.0, 0.0, 0.0, dchi}, psi, 0).empty());
}

}  // namespace
}  // namespace coopnav::sim
