#include "coopnav/core/rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "coopnav/core/units.hpp"

namespace coopnav::core {
namespace {

TEST(CoreRotation, SkewTimesVectorIsTheCrossProduct) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 10.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d a(g(rng), g(rng), g(rng)), v(g(rng), g(rng), g(rng));
    EXPECT_LT((skew(a) * v - a.cross(v)).norm(), 1e-12 * (1.0 + a.norm() * v.norm()));
    EXPECT_EQ(skew(a).transpose(), -skew(a));
  }
}

TEST(CoreRotation, SkewIsTheSmallAngleRotation) {
  const Eigen::Vector3d rho(1e-4, -2e-4, 3e-4);
  const Eigen::Matrix3d exact = Eigen::AngleAxisd(rho.norm(), rho.normalized()).toRotationMatrix();
  EXPECT_LT((exact - (Eigen::Matrix3d::Identity() + skew(rho))).norm(), rho.squaredNorm());
}

TEST(CoreRotation, Euler321TurnsAboutDownThenRightThenForward) {
  // Heading 90 deg: the body's forward axis points east.
  const Eigen::Quaterniond q_nb = quaternion_from_euler_321(deg_to_rad(90.0), 0.0, 0.0);
  EXPECT_LT((q_nb * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  // Pitch up 30 deg: forward rises (negative down).
  const Eigen::Quaterniond q_pitch = quaternion_from_euler_321(0.0, deg_to_rad(30.0), 0.0);
  EXPECT_NEAR((q_pitch * Eigen::Vector3d::UnitX()).z(), -0.5, 1e-15);
  // Roll right 30 deg: the right wing goes down.
  const Eigen::Quaterniond q_roll = quaternion_from_euler_321(0.0, 0.0, deg_to_rad(30.0));
  EXPECT_NEAR((q_roll * Eigen::Vector3d::UnitY()).z(), 0.5, 1e-15);
  // The sequence: Rz(psi) Ry(theta) Rx(phi).
  const double psi = 0.3, theta = -0.2, phi = 0.1;
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                    Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                    Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix());
  EXPECT_LT((quaternion_from_euler_321(psi, theta, phi).toRotationMatrix() - expected).norm(), 1e-15);
}

}  // namespace
}  // namespace coopnav::core
