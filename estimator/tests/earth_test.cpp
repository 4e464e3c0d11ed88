#include "coopnav/estimator/earth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace coopnav::estimator::earth {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Published WGS84 normal gravity on the ellipsoid (NIMA TR8350.2, table 3.4):
// equator 9.7803253359, pole 9.8321849378 m/s^2.
TEST(Earth, NormalGravityMatchesWgs84Publication) {
  EXPECT_NEAR(gravity_ned_mps2(0.0, 0.0).z(), 9.7803253359, 1e-9);
  EXPECT_NEAR(gravity_ned_mps2(90.0 * kDeg, 0.0).z(), 9.8321849378, 1e-9);
  // Somigliana's closed form with the published constants, at other latitudes.
  for (double lat_deg : {17.0, 45.0, 62.5}) {
    const double s2 = std::pow(std::sin(lat_deg * kDeg), 2);
    const double somigliana =
        9.7803253359 * (1.0 + 0.00193185265241 * s2) / std::sqrt(1.0 - 0.00669437999013 * s2);
    EXPECT_NEAR(gravity_ned_mps2(lat_deg * kDeg, 0.0).z(), somigliana, 1e-9) << lat_deg;
    EXPECT_NEAR(gravity_ned_mps2(lat_deg * kDeg, 0.0).x(), 0.0, 1e-12);
  }
}

TEST(Earth, GravityDecreasesWithHeightByTheFreeAirGradient) {
  const double g0 = gravity_ned_mps2(40.8 * kDeg, 0.0).z();
  const double g1 = gravity_ned_mps2(40.8 * kDeg, 100.0).z();
  EXPECT_NEAR((g0 - g1) / 100.0, 3.086e-6, 0.01e-6);  // about 0.3086 mGal/m
}

TEST(Earth, RadiiOfCurvature) {
  const Radii eq = radii_of_curvature(0.0);
  EXPECT_NEAR(eq.transverse_m, kSemiMajorAxis_m, 1e-6);
  EXPECT_NEAR(eq.meridian_m, 6335439.327, 1e-3);
  const Radii pole = radii_of_curvature(90.0 * kDeg);
  EXPECT_NEAR(pole.meridian_m, pole.transverse_m, 1e-6);  // both equal a^2/b at the pole
  EXPECT_NEAR(pole.transverse_m, 6399593.626, 1e-3);
}

TEST(Earth, EarthRateInNed) {
  const Eigen::Vector3d w = earth_rate_ned_radps(30.0 * kDeg);
  EXPECT_NEAR(w.norm(), kRotationRate_radps, 1e-18);
  EXPECT_GT(w.x(), 0.0);
  EXPECT_LT(w.z(), 0.0);  // points up (negative down) in the northern hemisphere
}

}  // namespace
}  // namespace coopnav::estimator::earth
