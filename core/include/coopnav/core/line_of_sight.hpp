// Azimuth and elevation of a line of sight, eq. (9) of Causa & Fasano 2021, its Jacobian and the
// way back. u is a direction in the paper's camera frame (CRF: axis 1 boresight, 2 right, 3 down)
// and need not be unit length: Az = atan2(u2, u1) (> 0 right of the boresight), El = -asin(u3/|u|)
// (> 0 above it), written atan2(-u3, |(u1, u2)|), the same angle, free of the scale and exact near
// +-90 deg. On a NED vector the same functions give the azimuth from north and the elevation above
// the horizon. Naming rule: core.hpp.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace coopnav::core {

// Eq. (9): [Az, El] of u.
inline Eigen::Vector2d azimuth_elevation_rad(const Eigen::Vector3d& u) {
  return {std::atan2(u.y(), u.x()), std::atan2(-u.z(), std::hypot(u.x(), u.y()))};
}

// d[Az, El]/du (rows dAz/du and dEl/du) for any u with a non-zero horizontal part (u1, u2).
inline Eigen::Matrix<double, 2, 3> azimuth_elevation_jacobian(const Eigen::Vector3d& u) {
  const double h2 = u.x() * u.x() + u.y() * u.y();
  const double h = std::sqrt(h2);
  const double n2 = h2 + u.z() * u.z();
  Eigen::Matrix<double, 2, 3> J;
  J << -u.y() / h2, u.x() / h2, 0.0,  //
      u.x() * u.z() / (h * n2), u.y() * u.z() / (h * n2), -h / n2;
  return J;
}

// Eq. (9) inverted: the unit vector of an [Az, El] pair.
inline Eigen::Vector3d unit_from_azimuth_elevation(const Eigen::Vector2d& azel_rad) {
  const double az = azel_rad.x(), el = azel_rad.y();
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

}  // namespace coopnav::core
