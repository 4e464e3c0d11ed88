#include "coopnav/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/earth.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;
const GeodeticOrigin kNaples{40.85 * kDeg_rad, 14.25 * kDeg_rad, 0.0};

TEST(Trajectory, StaticVehicleMeasuresGravityAndEarthRate) {
  LineParams p;
  p.r0_ned_m = {0, 0, -20};
  p.heading0_rad = 90 * kDeg_rad;
  const auto path = make_line(p);
  const TruthState x = truth_at(*path, kNaples, 10.0);
  EXPECT_NEAR(x.height_m, 20.0, 1e-9);
  EXPECT_LT(x.v_ned_mps.norm(), 1e-12);
  // Level, nose east: the accelerometer reads -g along body z (up), the gyro the Earth rate.
  const double g = estimator::earth::gravity_ned_mps2(x.lat_rad, x.height_m).z();
  EXPECT_NEAR(x.specific_force_b_mps2.z(), -g, 1e-9);
  // Only the normal's tiny deflection above the ellipsoid (~1e-7 m/s^2 at 20 m) is horizontal.
  EXPECT_NEAR(x.specific_force_b_mps2.head<2>().norm(), 0.0, 1e-6);
  EXPECT_NEAR(x.omega_ib_b_radps.norm(), core::earth::kRotationRate_radps, 1e-12);
  // Nose east: the north component of Earth rate lies along body -y.
  EXPECT_NEAR(x.omega_ib_b_radps.y(), -core::earth::kRotationRate_radps * std::cos(x.lat_rad), 1e-12);
}

TEST(Trajectory, VelocityIsTheDerivativeOfPosition) {
  LineParams p;
  p.course_rad = 90 * kDeg_rad;
  p.speed_mps = 5.0;
  p.lateral_amplitude_m = 20.0;
  p.lateral_period_s = 40.0;
  const auto path = make_line(p);
  const double h = 1e-2;  // large enough that latitude rounding stays below 1e-7 m/s
  for (double t : {3.0, 77.7, 250.0}) {
    const TruthState a = truth_at(*path, kNaples, t - h), b = truth_at(*path, kNaples, t + h);
    const TruthState x = truth_at(*path, kNaples, t);
    const core::earth::Radii r = core::earth::radii_of_curvature(x.lat_rad);
    const double vn = (b.lat_rad - a.lat_rad) / (2 * h) * (r.meridian_m + x.height_m);
    const double ve = (b.lon_rad - a.lon_rad) / (2 * h) * (r.transverse_m + x.height_m) * std::cos(x.lat_rad);
    EXPECT_NEAR(x.v_ned_mps.x(), vn, 1e-5);
    EXPECT_NEAR(x.v_ned_mps.y(), ve, 1e-5);
    EXPECT_NEAR(x.a_ned_mps2.x(), (b.v_ned_mps.x() - a.v_ned_mps.x()) / (2 * h), 1e-5);
  }
}

TEST(Trajectory, HeadingRotationAndBodyRate) {
  LineParams p;
  p.heading0_rad = 90 * kDeg_rad;
  p.heading_period_s = 100.0;
  const auto path = make_line(p);
  const TruthState x = truth_at(*path, kNaples, 25.0);
  EXPECT_NEAR(x.euler_321_rad.x(), 180 * kDeg_rad, 1e-12);  // a quarter turn after 25 s
  EXPECT_NEAR(x.omega_nb_b_radps.z(), 2 * std::numbers::pi / 100.0, 1e-12);
}

TEST(Trajectory, FormationOffsetFollowsTheBase) {
  LineParams p;
  p.speed_mps = 5.0;
  std::shared_ptr<const Path> chief = make_line(p);
  const auto deputy = make_offset(chief, {100.0, 0.0, 0.0});
  for (double t : {0.0, 100.0}) {
    EXPECT_NEAR((deputy->at(t).r_ned_m - chief->at(t).r_ned_m - Eigen::Vector3d(100, 0, 0)).norm(), 0.0,
                1e-12);
  }
}

}  // namespace
}  // namespace coopnav::sim
