#include "coopnav/core/earth.hpp"

#include <gtest/gtest.h>

#include "coopnav/core/units.hpp"

namespace coopnav::core::earth {
namespace {

TEST(CoreEarth, RadiiOfCurvature) {
  const Radii eq = radii_of_curvature(0.0);
  EXPECT_NEAR(eq.transverse_m, kSemiMajorAxis_m, 1e-6);
  EXPECT_NEAR(eq.meridian_m, 6335439.327, 1e-3);
  const Radii pole = radii_of_curvature(deg_to_rad(90.0));
  EXPECT_NEAR(pole.meridian_m, pole.transverse_m, 1e-6);  // both equal a^2/b at the pole
  EXPECT_NEAR(pole.transverse_m, 6399593.626, 1e-3);
}

TEST(CoreEarth, EarthRateInNed) {
  EXPECT_EQ(kRotationRate_radps, 7.2921151467e-5);  // IS-GPS-200, as RTKLIB's OMGE
  const Eigen::Vector3d w = earth_rate_ned_radps(deg_to_rad(30.0));
  EXPECT_NEAR(w.norm(), kRotationRate_radps, 1e-18);
  EXPECT_GT(w.x(), 0.0);
  EXPECT_LT(w.z(), 0.0);  // points up (negative down) in the northern hemisphere
  EXPECT_NEAR(earth_rate_ned_radps(deg_to_rad(90.0)).z(), -kRotationRate_radps, 1e-20);
}

}  // namespace
}  // namespace coopnav::core::earth
