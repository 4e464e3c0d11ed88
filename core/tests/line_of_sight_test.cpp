#include "coopnav/core/line_of_sight.hpp"

#include <gtest/gtest.h>

#include <random>

#include "coopnav/core/units.hpp"

namespace coopnav::core {
namespace {

// Eq. (9) in the paper's CRF: axis 1 boresight, axis 2 right, axis 3 down.
TEST(CoreLineOfSight, AxisVectors) {
  const auto azel = [](double u1, double u2, double u3) { return azimuth_elevation_rad({u1, u2, u3}); };
  EXPECT_EQ(azel(1, 0, 0), Eigen::Vector2d(0.0, 0.0));        // boresight
  EXPECT_NEAR(azel(0, 1, 0).x(), deg_to_rad(90.0), 1e-15);    // right: positive azimuth
  EXPECT_NEAR(azel(0, -1, 0).x(), deg_to_rad(-90.0), 1e-15);  // left
  EXPECT_NEAR(azel(-1, 0, 0).x(), deg_to_rad(180.0), 1e-15);  // behind: atan2 keeps the quadrant
  EXPECT_NEAR(azel(0, 0, -1).y(), deg_to_rad(90.0), 1e-15);   // up (negative axis 3): positive elevation
  EXPECT_NEAR(azel(0, 0, 1).y(), deg_to_rad(-90.0), 1e-15);   // down
  EXPECT_NEAR(azel(1, 1, 0).x(), deg_to_rad(45.0), 1e-15);
  EXPECT_NEAR(azel(1, 0, -1).y(), deg_to_rad(45.0), 1e-15);
  // Scale-free: El = -asin(u3 / |u|) for any length.
  const Eigen::Vector3d u(3.0, -4.0, 2.0);
  EXPECT_NEAR(azimuth_elevation_rad(250.0 * u).y(), -std::asin(u.z() / u.norm()), 1e-15);
  EXPECT_EQ(azimuth_elevation_rad(250.0 * u), azimuth_elevation_rad(u));
}

TEST(CoreLineOfSight, InverseGivesTheUnitVector) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d u(g(rng), g(rng), g(rng));
    EXPECT_LT((unit_from_azimuth_elevation(azimuth_elevation_rad(u)) - u.normalized()).norm(), 1e-14);
  }
}

TEST(CoreLineOfSight, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 50.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d u(g(rng), g(rng), g(rng));
    if (std::hypot(u.x(), u.y()) < 0.05 * u.norm()) continue;  // near the vertical Az is undefined
    const Eigen::Matrix<double, 2, 3> J = azimuth_elevation_jacobian(u);
    const double h = 1e-6 * u.norm();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d du = Eigen::Vector3d::Unit(k) * h;
      Eigen::Vector2d d = azimuth_elevation_rad(u + du) - azimuth_elevation_rad(u - du);
      d.x() = wrap_pi(d.x());
      const Eigen::Vector2d fd = d / (2.0 * h);
      EXPECT_LT((J.col(k) - fd).norm(), 1e-6 * (J.col(k).norm() + 1.0 / u.norm()))
          << u.transpose() << " " << k;
    }
  }
  // Along the boresight of a unit vector: dAz/du2 = 1, dEl/du3 = -1, nothing along u.
  const Eigen::Matrix<double, 2, 3> J = azimuth_elevation_jacobian(Eigen::Vector3d::UnitX());
  Eigen::Matrix<double, 2, 3> expected;
  expected << 0, 1, 0, 0, 0, -1;
  EXPECT_LT((J - expected).norm(), 1e-15);
}

}  // namespace
}  // namespace coopnav::core
