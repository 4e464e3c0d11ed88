#include "coopnav/estimator/earth.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "coopnav/core/units.hpp"

namespace coopnav::estimator::earth {
namespace {

using core::kDeg_rad;

// Published WGS84 normal gravity on the ellipsoid (NIMA TR8350.2, table 3.4):
// equator 9.7803253359, pole 9.8321849378 m/s^2.
TEST(Earth, NormalGravityMatchesWgs84Publication) {
  EXPECT_NEAR(gravity_ned_mps2(0.0, 0.0).z(), 9.7803253359, 1e-9);
  EXPECT_NEAR(gravity_ned_mps2(90.0 * kDeg_rad, 0.0).z(), 9.8321849378, 1e-9);
  // Somigliana's closed form with the published constants, at other latitudes.
  for (double lat_deg : {17.0, 45.0, 62.5}) {
    const double s2 = std::pow(std::sin(lat_deg * kDeg_rad), 2);
    const double somigliana =
        9.7803253359 * (1.0 + 0.00193185265241 * s2) / std::sqrt(1.0 - 0.00669437999013 * s2);
    EXPECT_NEAR(gravity_ned_mps2(lat_deg * kDeg_rad, 0.0).z(), somigliana, 1e-9) << lat_deg;
    EXPECT_NEAR(gravity_ned_mps2(lat_deg * kDeg_rad, 0.0).x(), 0.0, 1e-12);
  }
}

TEST(Earth, GravityDecreasesWithHeightByTheFreeAirGradient) {
  const double g0 = gravity_ned_mps2(40.8 * kDeg_rad, 0.0).z();
  const double g1 = gravity_ned_mps2(40.8 * kDeg_rad, 100.0).z();
  EXPECT_NEAR((g0 - g1) / 100.0, 3.086e-6, 0.01e-6);  // about 0.3086 mGal/m
}

}  // namespace
}  // namespace coopnav::estimator::earth
