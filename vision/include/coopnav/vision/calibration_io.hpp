// Camera calibration readers: OpenCV FileStorage YAML, ROS camera_info YAML and Kalibr
// camchain(-imucam).yaml, all into one CameraModel. A malformed file raises CalibrationError whose
// message names the file and the field that is wrong.
#pragma once

#include <stdexcept>
#include <string>

#include "coopnav/vision/camera_model.hpp"

namespace coopnav::vision {

class CalibrationError : public std::runtime_error {
 public:
  CalibrationError(const std::string& path, const std::string& field, const std::string& problem);
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

enum class CalibrationFormat { opencv_yaml, ros_camera_info, kalibr_camchain };

// OpenCV FileStorage YAML as written by OpenCV's calibration tools: image_width, image_height,
// camera_matrix, distortion_coefficients (4 or 5 values); optional distortion_model
// (plumb_bob|radtan|equidistant|fisheye), C_bc (3x3, body -> OpenCV camera axes), r_sc_b_m (3x1) and
// time_offset_s, the coopnav extensions for extrinsics.
CameraModel read_opencv_calibration(const std::string& path);

// ROS sensor_msgs/CameraInfo YAML (camera_calibration_parsers): image_width, image_height,
// camera_matrix, distortion_model (plumb_bob|equidistant), distortion_coefficients.
// No extrinsics: the CameraModel defaults stay in place.
CameraModel read_ros_camera_info(const std::string& path);

// Kalibr camchain-imucam.yaml: camera_model (pinhole), intrinsics [fu fv pu pv],
// distortion_model (radtan|equidistant|none), distortion_coeffs, resolution [w h], and when present
// T_cam_imu (4x4, IMU taken as the body frame) and timeshift_cam_imu (s).
CameraModel read_kalibr_camchain(const std::string& path, const std::string& camera = "cam0");

// Detects the format from the file's content and reads it.
CalibrationFormat detect_calibration_format(const std::string& path);
CameraModel read_calibration(const std::string& path);

}  // namespace coopnav::vision
