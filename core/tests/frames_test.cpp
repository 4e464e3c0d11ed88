#include "coopnav/core/frames.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <random>

#include "coopnav/core/units.hpp"

namespace coopnav::core {
namespace {

TEST(CoreFrames, CenIsOrthonormalAndRightHanded) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> lat(-deg_to_rad(90.0), deg_to_rad(90.0)), lon(-4.0, 4.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d C = C_en(lat(rng), lon(rng));
    EXPECT_LT((C * C.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    EXPECT_NEAR(C.determinant(), 1.0, 1e-15);
  }
}

TEST(CoreFrames, CenTakesNedAxesToEcefAtKnownPoints) {
  // On the equator at the prime meridian: north = +z, east = +y, down = -x of ECEF.
  Eigen::Matrix3d expected;
  expected << 0, 0, -1,  //
      0, 1, 0,           //
      1, 0, 0;
  EXPECT_LT((C_en(0.0, 0.0) - expected).norm(), 1e-15);
  // At the north pole on the prime meridian: north = -x, east = +y, down = -z.
  expected << -1, 0, 0,  //
      0, 1, 0,           //
      0, 0, -1;
  EXPECT_LT((C_en(deg_to_rad(90.0), 0.0) - expected).norm(), 1e-15);
  // At 90 deg east on the equator: east = -x.
  EXPECT_LT((C_en(0.0, deg_to_rad(90.0)).col(1) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  EXPECT_EQ(C_ne(0.3, 1.2), C_en(0.3, 1.2).transpose());
}

TEST(CoreFrames, EcefAndNedAgreeWithGeographicLib) {
  // Naples, where the paper's scenarios fly.
  const Geodetic naples{deg_to_rad(40.85), deg_to_rad(14.25), 35.0};
  const GeographicLib::Geocentric& wgs84 = GeographicLib::Geocentric::WGS84();
  double x = 0.0, y = 0.0, z = 0.0;
  std::vector<double> M(9);  // ENU axes in ECEF (columns), row-major
  wgs84.Forward(40.85, 14.25, 35.0, x, y, z, M);
  EXPECT_LT((ecef_from_geodetic(naples) - Eigen::Vector3d(x, y, z)).norm(), 1e-8);
  const Eigen::Matrix3d C = C_en(naples.lat_rad, naples.lon_rad);
  for (int row = 0; row < 3; ++row) {
    EXPECT_NEAR(C(row, 0), M[3 * row + 1], 1e-15);   // north
    EXPECT_NEAR(C(row, 1), M[3 * row + 0], 1e-15);   // east
    EXPECT_NEAR(C(row, 2), -M[3 * row + 2], 1e-15);  // down = -up
  }
  // A point 100 m north, 20 m west, 40 m up of the origin, by GeographicLib's local ENU frame.
  const GeographicLib::LocalCartesian enu(40.85, 14.25, 35.0);
  double lat_deg = 0.0, lon_deg = 0.0, h_m = 0.0;
  enu.Reverse(-20.0, 100.0, 40.0, lat_deg, lon_deg, h_m);
  const Eigen::Vector3d r_e = ecef_from_geodetic(deg_to_rad(lat_deg), deg_to_rad(lon_deg), h_m);
  EXPECT_LT((ned_from_ecef(r_e, naples) - Eigen::Vector3d(100.0, -20.0, -40.0)).norm(), 1e-8);
}

TEST(CoreFrames, GeodeticEcefAndNedRoundTrips) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> lat(-deg_to_rad(90.0), deg_to_rad(90.0));
  std::uniform_real_distribution<double> lon(-deg_to_rad(180.0), deg_to_rad(180.0)), h(-500.0, 3e4);
  std::normal_distribution<double> offset(0.0, 1e3);
  for (int i = 0; i < 500; ++i) {
    const Geodetic g{lat(rng), lon(rng), h(rng)};
    const Geodetic back = geodetic_from_ecef(ecef_from_geodetic(g));
    EXPECT_NEAR(back.lat_rad, g.lat_rad, 1e-13);
    if (std::abs(g.lat_rad) < deg_to_rad(89.9)) {
      EXPECT_NEAR(wrap_pi(back.lon_rad - g.lon_rad), 0.0, 1e-13);
    }
    EXPECT_NEAR(back.height_m, g.height_m, 1e-6);
    const Eigen::Vector3d r_ned(offset(rng), offset(rng), offset(rng));
    EXPECT_LT((ned_from_ecef(ecef_from_ned(r_ned, g), g) - r_ned).norm(), 1e-8);
  }
  const Geodetic pole = geodetic_from_ecef(ecef_from_geodetic(deg_to_rad(-90.0), 0.0, 10.0));
  EXPECT_NEAR(pole.lat_rad, deg_to_rad(-90.0), 1e-15);
  EXPECT_NEAR(pole.height_m, 10.0, 1e-6);
}

}  // namespace
}  // namespace coopnav::core
