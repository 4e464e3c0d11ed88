// Synthetic camera frames for tests, the simulator and live runs: a sky (gradient + clouds) or
// ground (textured) background, multirotor deputies drawn at the angular size their range gives,
// optical blur, exposure and sensor noise (shot + read). Deterministic for a seed and frame index;
// the truth pixel of every deputy comes back with the frame.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "coopnav/vision/camera_model.hpp"
#include "coopnav/vision/image.hpp"

namespace coopnav::vision {

enum class Background { sky, ground };

struct RendererParams {
  Background background = Background::sky;
  std::uint64_t seed = 1;
  double blur_sigma_px = 0.8;     // optics + focus, Gaussian
  double exposure_gain = 1.0;     // scales the scene radiance (1: nominal exposure)
  double read_noise_dn = 2.0;     // per pixel, Gaussian
  double electrons_per_dn = 4.0;  // shot noise: variance = signal_dn / electrons_per_dn
  double sky_zenith_dn = 150.0;   // sky brightness at the top of the image
  double sky_horizon_dn = 205.0;  // and at the bottom
  double cloud_cover = 0.45;      // 0: clear sky, 1: overcast
  double ground_mean_dn = 105.0;
  double ground_contrast_dn = 45.0;
  int ground_margin_px = 256;  // texture beyond the image so that it can be shifted
};

struct RenderDeputy {
  int deputy_id = 0;
  Eigen::Vector3d r_cd_cv_m = Eigen::Vector3d(0, 0, 50);  // camera -> deputy CoM, OpenCV camera axes
  double span_m = 0.65;                                   // rotor tip to rotor tip
  double yaw_rad = 0.0;                                   // shape orientation in the image
  double darkness = 0.6;  // fraction of the background removed at full coverage; < 0: brighter than it
};

struct RenderedDeputy {
  int deputy_id = 0;
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  // projection of the CoM (pixel centres at integers)
  double size_px = 0.0;                                // span on the image
  bool in_view = false;
};

struct RenderedFrame {
  Image image;  // mono8
  std::vector<RenderedDeputy> truth;
};

class FrameRenderer {
 public:
  FrameRenderer(const CameraModel& camera, const RendererParams& params);
  ~FrameRenderer();
  FrameRenderer(FrameRenderer&&) noexcept;
  FrameRenderer& operator=(FrameRenderer&&) noexcept;

  // ground_offset_px: where the ground texture sits (its motion in the image between frames is
  // the difference of two offsets); ignored for the sky.
  RenderedFrame render(std::int64_t frame_index, const std::vector<RenderDeputy>& deputies,
                       const Eigen::Vector2d& ground_offset_px = Eigen::Vector2d::Zero()) const;

  // The same into an existing frame (reuses its buffer).
  void render_into(RenderedFrame& out, std::int64_t frame_index, const std::vector<RenderDeputy>& deputies,
                   const Eigen::Vector2d& ground_offset_px = Eigen::Vector2d::Zero()) const;

  const CameraModel& camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::vision
