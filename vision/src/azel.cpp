#include "coopnav/vision/azel.hpp"

#include <Eigen/LU>
#include <cmath>

namespace coopnav::vision {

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
  const Eigen::Vector3d u_crf = crf_from_cv(Eigen::Vector3d(xn.x(), xn.y(), 1.0));
  const Eigen::Matrix2d J =
      azel_jacobian_wrt_crf(u_crf) * C_cv_crf().transpose() * ducv_dxn * dpix_dxn.inverse();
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
