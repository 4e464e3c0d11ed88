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

}  // namespace
}  // namespace coopnav::sim
