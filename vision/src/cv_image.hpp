// Private bridge between coopnav::vision::Image and cv::Mat (no copies).
#pragma once

#include <opencv2/core.hpp>

#include "coopnav/vision/image.hpp"

namespace coopnav::vision {

inline int cv_type(PixelFormat f) {
  switch (f) {
    case PixelFormat::mono8:
      return CV_8UC1;
    case PixelFormat::mono16:
      return CV_16UC1;
    case PixelFormat::bgr8:
      return CV_8UC3;
    case PixelFormat::float32:
      return CV_32FC1;
  }
  return CV_8UC1;
}

// The caller must check image.consistent() first.
inline cv::Mat as_mat(Image& image) {
  return cv::Mat(image.height, image.width, cv_type(image.format), image.data.data());
}
inline cv::Mat as_mat(const Image& image) {
  return cv::Mat(image.height, image.width, cv_type(image.format),
                 const_cast<std::uint8_t*>(image.data.data()));
}

// Copies a cv::Mat of a supported type into an Image.
Image image_from_mat(const cv::Mat& mat);

}  // namespace coopnav::vision
