// Azimuth and elevation of a pixel's line of sight, Causa & Fasano 2021 eq. (9), and their
// covariance from the pixel covariance through the Jacobian of the full camera model (distortion
// included). Eq. (9) itself is core's (coopnav/core/line_of_sight.hpp); this header gives it the
// vision library's AzEl type and the OpenCV camera axes.
//
// The paper's CRF: axis 1 boresight, axis 2 right, axis 3 down. OpenCV's camera frame: x right,
// y down, z boresight. Hence u_crf = (z, x, y) of the OpenCV vector, and
//   Az = atan2(u_crf(2), u_crf(1)),  El = -asin(u_crf(3) / |u_crf|)   (eq. 9, atan2 for all quadrants)
// so Az > 0 is to the right of the boresight and El > 0 is above it.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/vision/camera_model.hpp"

namespace coopnav::vision {

struct AzEl {
  double az_rad = 0.0;
  double el_rad = 0.0;
};

// u_crf = (z, x, y) of a vector on OpenCV camera axes.
inline Eigen::Vector3d crf_from_cv(const Eigen::Vector3d& v_cv) { return {v_cv.z(), v_cv.x(), v_cv.y()}; }
inline Eigen::Vector3d cv_from_crf(const Eigen::Vector3d& v_crf) { return {v_crf.y(), v_crf.z(), v_crf.x()}; }
// The same as a rotation: v_cv = C_cv_crf() v_crf.
inline const Eigen::Matrix3d& C_cv_crf() {
  static const Eigen::Matrix3d C = (Eigen::Matrix3d() << 0, 1, 0, 0, 0, 1, 1, 0, 0).finished();
  return C;
}

// Eq. (9) for any non-zero direction (it need not be unit length).
inline AzEl azel_from_crf(const Eigen::Vector3d& u_crf) {
  const Eigen::Vector2d azel_rad = core::azimuth_elevation_rad(u_crf);
  return {azel_rad.x(), azel_rad.y()};
}

// d(Az, El)/d(u_crf) for an unnormalised direction.
inline Eigen::Matrix<double, 2, 3> azel_jacobian_wrt_crf(const Eigen::Vector3d& u_crf) {
  return core::azimuth_elevation_jacobian(u_crf);
}

// Unit LOS in CRF for an (Az, El) pair.
inline Eigen::Vector3d crf_from_azel(const AzEl& azel) {
  return core::unit_from_azimuth_elevation({azel.az_rad, azel.el_rad});
}

// d(Az, El)/d(pixel) of the full model (pixel -> undistort -> LOS -> eq. 9).
std::optional<Eigen::Matrix2d> azel_jacobian_wrt_pixel(const CameraModel& cam,
                                                       const Eigen::Vector2d& pixel_px);

struct AzElMeasurement {
  AzEl azel;
  Eigen::Matrix2d cov_rad2 = Eigen::Matrix2d::Zero();  // (Az, El) covariance
  Eigen::Vector3d los_cv = Eigen::Vector3d::UnitZ();   // unit LOS on OpenCV camera axes
};

// Az/El of a pixel with cov = J cov_px J^T. nullopt for non-finite input or a pixel the model
// cannot invert.
std::optional<AzElMeasurement> azel_from_pixel(const CameraModel& cam, const Eigen::Vector2d& pixel_px,
                                               const Eigen::Matrix2d& cov_px2);

}  // namespace coopnav::vision
