#include "coopnav/core/units.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace coopnav::core {
namespace {

TEST(CoreUnits, DegreesAndRadians) {
  EXPECT_DOUBLE_EQ(180.0 * kDeg_rad, std::numbers::pi);
  EXPECT_DOUBLE_EQ(deg_to_rad(90.0), std::numbers::pi / 2.0);
  EXPECT_DOUBLE_EQ(rad_to_deg(std::numbers::pi / 4.0), 45.0);
  for (double a_deg : {-720.0, -33.3, 0.0, 0.03, 179.9, 1e4})
    EXPECT_NEAR(rad_to_deg(deg_to_rad(a_deg)), a_deg, 1e-12);
  static_assert(deg_to_rad(180.0) == std::numbers::pi);  // usable in constant expressions
}

TEST(CoreUnits, WrapPiKeepsTheShortWayRound) {
  EXPECT_NEAR(wrap_pi(deg_to_rad(350.0)), deg_to_rad(-10.0), 1e-15);
  EXPECT_NEAR(wrap_pi(deg_to_rad(-190.0)), deg_to_rad(170.0), 1e-15);
  EXPECT_NEAR(wrap_pi(deg_to_rad(725.0)), deg_to_rad(5.0), 1e-14);
  EXPECT_DOUBLE_EQ(wrap_pi(0.25), 0.25);
  for (double a = -20.0; a < 20.0; a += 0.37) EXPECT_LE(std::abs(wrap_pi(a)), std::numbers::pi);
}

}  // namespace
}  // namespace coopnav::core
