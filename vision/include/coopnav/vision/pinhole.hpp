// Pinhole camera with radial-tangential distortion: pixel <-> unit line of sight
// in the OpenCV camera frame (x right, y down, z along the boresight).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

namespace coopnav::vision {

struct PinholeRadtan {
  double fx_px = 0.0, fy_px = 0.0, cx_px = 0.0, cy_px = 0.0;
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3 (OpenCV order)
  int width_px = 0, height_px = 0;
};

// Unit LOS in the OpenCV camera frame for a (distorted) pixel.
Eigen::Vector3d los_from_pixel(const PinholeRadtan& cam, const Eigen::Vector2d& pixel);

// Pixel of a LOS; nullopt when the direction is behind the camera.
std::optional<Eigen::Vector2d> pixel_from_los(const PinholeRadtan& cam, const Eigen::Vector3d& los_cam);

}  // namespace coopnav::vision
