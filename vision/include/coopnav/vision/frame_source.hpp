// Where frames come from: the renderer, a video file, an image folder or a camera device
// (cv::VideoCapture), each frame with a GPS time stamp. Frames come out as mono8.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/vision/image.hpp"
#include "coopnav/vision/renderer.hpp"

namespace coopnav::vision {

struct Frame {
  Image image;  // mono8
  std::int64_t t_gps_ns = 0;
  std::int64_t index = 0;
  std::vector<RenderedDeputy> truth;  // rendered frames only
  std::string name;                   // image folders: the file name (no directory)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, or nullopt at the end or on an error (see error()).
  virtual std::optional<Frame> next() = 0;
  // Empty while the source is healthy; the reason it stopped otherwise ("end of stream" at the end).
  virtual const std::string& error() const = 0;
};

// Rendered frames at a fixed rate; `scene` gives the deputies and the ground offset of frame k.
struct RenderedScene {
  std::vector<RenderDeputy> deputies;
  Eigen::Vector2d ground_offset_px = Eigen::Vector2d::Zero();
};
std::unique_ptr<FrameSource> make_renderer_source(FrameRenderer renderer, std::int64_t t0_gps_ns,
                                                  std::int64_t period_ns, std::int64_t frame_count,
                                                  std::function<RenderedScene(std::int64_t)> scene);

// A video file: stamps are t0 + the container's position of each frame (CAP_PROP_POS_MSEC), or
// t0 + index * period when the container gives none.
std::unique_ptr<FrameSource> make_video_source(const std::string& path, std::int64_t t0_gps_ns,
                                               std::int64_t fallback_period_ns);

// An image folder (png, jpg, tif, pgm, bmp) in name order. A file whose name (without extension)
// is an integer is stamped with it as GPS nanoseconds; otherwise t0 + index * period.
std::unique_ptr<FrameSource> make_image_folder_source(const std::string& directory, std::int64_t t0_gps_ns,
                                                      std::int64_t period_ns);

// Writes a mono8 image (format from the extension: png, pgm, tif, bmp); false with `error` set.
bool write_image(const std::string& path, const Image& image, std::string* error = nullptr);

// A camera device (V4L2 index); each frame is stamped by `clock` (GPS ns) right after the grab.
std::unique_ptr<FrameSource> make_camera_source(int device_index, std::function<std::int64_t()> clock);

}  // namespace coopnav::vision
