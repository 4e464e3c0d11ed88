// Classical small-target detector (targets of a few to ~20 px): local contrast by black-hat /
// top-hat morphology sized to the expected target, robust noise (median + MAD), hysteresis
// threshold, connected components with fragments merged, weighted sub-pixel centroid, a score and a
// pixel covariance that grows for faint, large or fragmented blobs. With a TemporalBackground the
// local contrast is the difference to the registered median of earlier frames instead (cluttered
// ground). Full-frame acquisition runs the same pipeline over the whole image.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/vision/image.hpp"

namespace coopnav::vision {

class TemporalBackground;

enum class Polarity { dark, bright, either };

struct PixelWindow {
  int x0 = 0, y0 = 0, width = 0, height = 0;
};

struct DetectorParams {
  Polarity polarity = Polarity::dark;
  double high_threshold_sigma = 6.0;  // a blob needs one pixel this far above the background
  double low_threshold_sigma = 3.0;   // and grows over pixels this far
  double min_noise_dn = 0.7;          // floor of the robust noise estimate
  int min_area_px = 3;
  double kernel_scale = 1.25;    // morphology kernel side = kernel_scale * expected size + 3 px
  double min_size_ratio = 0.25;  // accepted blob extent relative to the expected size
  double max_size_ratio = 3.0;
  double centroid_floor_px =
      0.03;  // model error kept in the covariance even for bright blobs (+0.3 % of the extent)
  double elongation_penalty = 0.8;  // score factor exp(-penalty * (elongation - 1))
  double min_score = 6.0;           // weaker blobs are not reported
  int max_detections = 8;           // per window
  int max_detections_full_frame = 32;
};

struct Detection {
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  // full-frame pixel, centres at integers
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();
  double score = 0.0;  // integrated SNR weighted by size consistency
  double snr = 0.0;    // peak of the smoothed contrast / its noise (matched filter)
  double peak_contrast_dn = 0.0;
  double extent_px = 0.0;   // largest bounding-box side of the blob
  double elongation = 1.0;  // sqrt of the ratio of the principal second moments
  int area_px = 0;
  int fragments = 1;
};

struct DetectionResult {
  std::string error;                  // empty when the frame and window were usable
  std::vector<Detection> detections;  // best score first
  PixelWindow window;                 // the window actually searched (clipped to the frame)
  double noise_sigma_dn = 0.0;
  int components = 0;  // connected components above the low threshold
  bool ok() const { return error.empty(); }
};

class SmallTargetDetector {
 public:
  explicit SmallTargetDetector(const DetectorParams& params = {});
  ~SmallTargetDetector();
  SmallTargetDetector(SmallTargetDetector&&) noexcept;
  SmallTargetDetector& operator=(SmallTargetDetector&&) noexcept;

  // Searches one window of a mono8 frame. background: the frame history for temporal mode, whose
  // newest frame must be `frame`. Reuses `out`'s storage (no allocation in steady state).
  void detect(const Image& frame, const PixelWindow& window, double expected_size_px, DetectionResult& out,
              const TemporalBackground* background = nullptr);
  DetectionResult detect(const Image& frame, const PixelWindow& window, double expected_size_px,
                         const TemporalBackground* background = nullptr);

  // The whole frame (acquisition when a deputy is lost).
  void detect_full_frame(const Image& frame, double expected_size_px, DetectionResult& out);

  const DetectorParams& params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::vision
