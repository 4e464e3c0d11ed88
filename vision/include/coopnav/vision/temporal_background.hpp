// History of earlier frames for background subtraction over cluttered ground. Each earlier frame is
// registered to the newest one with the predicted image motion of the static scene (from the chief's
// attitude and velocity), the registration refined by phase correlation, and the pixel-wise median
// of the registered frames is the background. A deputy that moves against the ground leaves the
// median and stays in the difference.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "coopnav/vision/image.hpp"

namespace coopnav::vision {

struct TemporalBackgroundParams {
  int history_frames = 5;          // earlier frames kept (odd: a clean median)
  bool refine = true;              // phase-correlation refinement of the predicted motion
  double max_refinement_px = 6.0;  // a larger correction is ignored (texture-less window)
};

class TemporalBackground {
 public:
  explicit TemporalBackground(const TemporalBackgroundParams& params = {});
  ~TemporalBackground();
  TemporalBackground(TemporalBackground&&) noexcept;
  TemporalBackground& operator=(TemporalBackground&&) noexcept;

  // Adds the newest frame (mono8). image_motion_px: predicted motion of the static scene in the
  // image from the previously pushed frame to this one (x right, y down). Returns an error text for
  // an unusable frame or motion, which is then not stored; empty on success. A frame of another
  // size clears the history.
  std::string push(const Image& frame, const Eigen::Vector2d& image_motion_px);

  int earlier_frames() const;  // frames available for the background
  bool ready() const;          // at least 3 earlier frames
  void clear();

  // Internal state, for the detector.
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::vision
