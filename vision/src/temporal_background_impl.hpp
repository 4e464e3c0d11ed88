// Private: the frame history of TemporalBackground and the registered median for a window.
#pragma once

#include <deque>
#include <opencv2/core.hpp>

#include "coopnav/vision/temporal_background.hpp"

namespace coopnav::vision {

struct TemporalBackground::Impl {
  struct Stored {
    cv::Mat frame;              // CV_8U copy
    Eigen::Vector2d offset_px;  // motion of the static scene from this frame to the newest one
  };
  TemporalBackgroundParams params;
  std::deque<Stored> frames;  // back() is the newest frame
  mutable cv::Mat hann, current_f, patch, registered_stack, shift_probe;
  mutable std::vector<cv::Mat> registered;

  // Median of the earlier frames registered onto `window` of the newest frame (CV_32F, window
  // size). Returns false when fewer than 3 earlier frames cover the window.
  bool background_for(const cv::Rect& window, cv::Mat& background_f) const;
};

}  // namespace coopnav::vision
