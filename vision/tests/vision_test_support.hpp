// Shared helpers for the vision tests: a Flea-like camera cut to a 200x200 window.
#pragma once

#include "coopnav/vision/camera_model.hpp"

namespace coopnav::vision::testing {

inline CameraModel window_camera(int width = 200, int height = 200) {
  CameraModel c;
  c.fx_px = c.fy_px = 1900.0;  // IFOV 0.030 deg, the paper's Flea
  c.cx_px = 0.5 * (width - 1);
  c.cy_px = 0.5 * (height - 1);
  c.width_px = width;
  c.height_px = height;
  return c;
}

// Camera -> deputy vector that puts the deputy at `pixel` with an image span of `size_px`.
inline Eigen::Vector3d deputy_at(const CameraModel& cam, const Eigen::Vector2d& pixel, double size_px,
                                 double span_m = 0.65) {
  const double range = span_m * cam.fx_px / size_px;
  return *los_from_pixel(cam, pixel) * range;
}

}  // namespace coopnav::vision::testing
