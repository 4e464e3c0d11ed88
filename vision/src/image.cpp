#include "coopnav/vision/image.hpp"

#include "cv_image.hpp"

namespace coopnav::vision {

const char* to_string(PixelFormat f) {
  switch (f) {
    case PixelFormat::mono8:
      return "mono8";
    case PixelFormat::mono16:
      return "mono16";
    case PixelFormat::bgr8:
      return "bgr8";
    case PixelFormat::float32:
      return "float32";
  }
  return "unknown";
}

Image image_from_mat(const cv::Mat& mat) {
  PixelFormat f = PixelFormat::mono8;
  switch (mat.type()) {
    case CV_8UC1:
      f = PixelFormat::mono8;
      break;
    case CV_16UC1:
      f = PixelFormat::mono16;
      break;
    case CV_8UC3:
      f = PixelFormat::bgr8;
      break;
    case CV_32FC1:
      f = PixelFormat::float32;
      break;
    default:
      return {};
  }
  Image out(mat.cols, mat.rows, f);
  mat.copyTo(as_mat(out));
  return out;
}

}  // namespace coopnav::vision
