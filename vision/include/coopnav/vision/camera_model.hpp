// Camera model: pinhole intrinsics with radial-tangential (OpenCV "plumb_bob", Kalibr "radtan") or
// equidistant (OpenCV fisheye, Kalibr "equidistant") distortion, resolution, body->camera
// extrinsics and the camera time offset.
//
// Frames. `cv` is OpenCV's camera frame: x right, y down, z along the boresight. The paper's CRF
// (Causa & Fasano 2021, eq. 9) has axis 1 along the boresight, axis 2 right, axis 3 down, so
// u_crf = (z, x, y) of the OpenCV vector (see coopnav/vision/azel.hpp). b is the chief's body frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace coopnav::vision {

enum class DistortionModel {
  none,         // ideal pinhole
  radtan,       // k1 k2 p1 p2 k3 (OpenCV order); k3 = 0 when the file gives four coefficients
  equidistant,  // k1 k2 k3 k4 on theta (OpenCV fisheye, Kalibr equidistant)
};

const char* to_string(DistortionModel model);

struct CameraModel {
  double fx_px = 0.0, fy_px = 0.0, cx_px = 0.0, cy_px = 0.0;
  DistortionModel distortion_model = DistortionModel::none;
  std::array<double, 5> distortion{};  // radtan: k1 k2 p1 p2 k3; equidistant: k1 k2 k3 k4 (5th unused)
  int width_px = 0, height_px = 0;

  // v_cv = C_bc_cv * v_b (the paper's C_b^c, expressed on OpenCV's camera axes). Default: a camera
  // looking along body x (forward), its image x along body y (right), image y along body z (down).
  Eigen::Matrix3d C_bc_cv = (Eigen::Matrix3d() << 0, 1, 0, 0, 0, 1, 1, 0, 0).finished();
  Eigen::Vector3d r_sc_b_m = Eigen::Vector3d::Zero();  // chief CoM -> camera origin, body frame
  // Kalibr's timeshift_cam_imu: t_imu = t_cam + time_offset. Add it to a camera stamp.
  std::int64_t time_offset_ns = 0;
  bool extrinsics_from_file = false;  // false: the defaults above are in use
};

// Empty when the model is usable; otherwise why not (non-finite or non-positive focal length, ...).
std::optional<std::string> validate(const CameraModel& cam);

// Distortion of a point on the normalised image plane (x/z, y/z) and its 2x2 Jacobian.
Eigen::Vector2d distort_normalized(const CameraModel& cam, const Eigen::Vector2d& xn,
                                   Eigen::Matrix2d* jacobian = nullptr);

// Unit LOS on OpenCV camera axes for a (distorted) pixel. Uses cv::undistortPoints (or its fisheye
// counterpart) with tight criteria, then Newton steps on the forward model so that the round trip
// pixel -> LOS -> pixel closes below 1e-6 px. Non-finite pixel -> nullopt.
std::optional<Eigen::Vector3d> los_from_pixel(const CameraModel& cam, const Eigen::Vector2d& pixel_px);

// Pixel of a LOS on OpenCV camera axes; nullopt when not in front of the camera or non-finite.
// Optional Jacobian d(pixel)/d(los) (2x3, for the unnormalised direction).
std::optional<Eigen::Vector2d> pixel_from_los(const CameraModel& cam, const Eigen::Vector3d& los_cv,
                                              Eigen::Matrix<double, 2, 3>* jacobian = nullptr);

// Whether a pixel lies inside the image (with an optional margin).
bool in_image(const CameraModel& cam, const Eigen::Vector2d& pixel_px, double margin_px = 0.0);

}  // namespace coopnav::vision
