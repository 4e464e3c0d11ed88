#include "coopnav/vision/pinhole.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace coopnav::vision {
namespace {

cv::Matx33d camera_matrix(const PinholeRadtan& c) {
  return {c.fx_px, 0.0, c.cx_px, 0.0, c.fy_px, c.cy_px, 0.0, 0.0, 1.0};
}

}  // namespace

Eigen::Vector3d los_from_pixel(const PinholeRadtan& cam, const Eigen::Vector2d& pixel) {
  std::vector<cv::Point2d> in{{pixel.x(), pixel.y()}}, out;
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(cam.distortion.data()));
  // The default 5 iterations leave up to 0.03 px with strong distortion.
  cv::undistortPoints(in, out, camera_matrix(cam), dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  return Eigen::Vector3d(out[0].x, out[0].y, 1.0).normalized();
}

std::optional<Eigen::Vector2d> pixel_from_los(const PinholeRadtan& cam, const Eigen::Vector3d& los_cam) {
  if (los_cam.z() <= 0.0) return std::nullopt;
  std::vector<cv::Point3d> in{{los_cam.x() / los_cam.z(), los_cam.y() / los_cam.z(), 1.0}};
  std::vector<cv::Point2d> out;
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(cam.distortion.data()));
  cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(cam), dist, out);
  return Eigen::Vector2d(out[0].x, out[0].y);
}

}  // namespace coopnav::vision
