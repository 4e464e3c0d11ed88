// Rotation helpers: the skew-symmetric (cross-product) matrix and the 3-2-1 Euler sequence.
// Naming rule: core.hpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace coopnav::core {

// [a x]: skew(a) * v == a.cross(v). The small-angle rotation of a vector rho is I + [rho x].
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

// q_ab = Rz(z) Ry(y) Rx(x): frame b is reached from frame a by turning z about axis 3, then y
// about the new axis 2, then x about the newest axis 1. With (heading, pitch, roll) it is q_nb
// (the paper's 3-2-1 sequence from NED to body).
inline Eigen::Quaterniond quaternion_from_euler_321(double z_rad, double y_rad, double x_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(z_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(y_rad, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(x_rad, Eigen::Vector3d::UnitX()));
}

}  // namespace coopnav::core
