#include "coopnav/vision/azel.hpp"

#include <Eigen/LU>
#include <cmath>

namespace coopnav::vision {

AzEl azel_from_crf(const Eigen::Vector3d& u) {
  const double horizontal = std::hypot(u.x(), u.y());
  return {std::atan2(u.y(), u.x()), -std::atan2(u.z(), horizontal)};  // atan2 form of -asin(u3/|u|)
}

Eigen::Matrix<double, 2, 3> azel_jacobian_wrt_crf(const Eigen::Vector3d& u) {
  const double h2 = u.x() * u.x() + u.y() * u.y();
  const double h = std::sqrt(h2);
  const double n2 = h2 + u.z() * u.z();
  Eigen::Matrix<double, 2, 3> J;
  J << -u.y() / h2, u.x() / h2, 0.0,  //
      u.z() * u.x() / (h * n2), u.z() * u.y() / (h * n2), -h / n2;
  return J;
}

Eigen::Vector3d crf_from_azel(const AzEl& a) {
  return {std::cos(a.el_rad) * std::cos(a.az_rad), std::cos(a.el_rad) * std::sin(a.az_rad),
          -std::sin(a.el_rad)};
}

std::optional<Eigen::Matrix2d> azel_jacobian_wrt_pixel(const CameraModel& cam, const Eigen::Vector2d& pixel) {
  const auto los = los_from_pixel(cam, pixel);
  if (!los) return std::nullopt;
  // u_cv = (xn, yn, 1): d(pixel)/d(xn) = F * J_distortion; invert it for d(xn)/d(pixel).
  const Eigen::Vector2d xn(los->x() / los->z(), los->y() / los->z());
  Eigen::Matrix2d Jd;
  distort_normalized(cam, xn, &Jd);
  const Eigen::Matrix2d dpix_dxn = Eigen::Vector2d(cam.fx_px, cam.fy_px).asDiagonal() * Jd;
  Eigen::Matrix<double, 3, 2> ducv_dxn = Eigen::Matrix<double, 3, 2>::Zero();
  ducv_dxn(0, 0) = 1.0;
  ducv_dxn(1, 1) = 1.0;
  Eigen::Matrix3d crf_from_cv_axes;
  crf_from_cv_axes << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const Eigen::Vector3d u_crf = crf_from_cv(Eigen::Vector3d(xn.x(), xn.y(), 1.0));
  const Eigen::Matrix2d J = azel_jacobian_wrt_crf(u_crf) * crf_from_cv_axes * ducv_dxn * dpix_dxn.inverse();
  if (!J.allFinite()) return std::nullopt;
  return J;
}

std::optional<AzElMeasurement> azel_from_pixel(const CameraModel& cam, const Eigen::Vector2d& pixel,
                                               const Eigen::Matrix2d& cov_px2) {
  if (!cov_px2.allFinite()) return std::nullopt;
  const auto los = los_from_pixel(cam, pixel);
  const auto J = azel_jacobian_wrt_pixel(cam, pixel);
  if (!los || !J) return std::nullopt;
  AzElMeasurement m;
  m.los_cv = *los;
  m.azel = azel_from_crf(crf_from_cv(*los));
  m.cov_rad2 = (*J) * cov_px2 * J->transpose();
  return m;
}

}  // namespace coopnav::vision
