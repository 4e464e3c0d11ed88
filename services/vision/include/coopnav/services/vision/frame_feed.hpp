// Real frames for the vision service: an image folder, a video file or a camera device, with the
// optional sidecar (an image folder's frames.csv, a video's FILE.csv) that gives a frame its stamp,
// the deputy it shows and the pan-tilt head's pointing, and the loop that feeds them to the node.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "coopnav/services/vision/core.hpp"
#include "coopnav/services/vision/node.hpp"
#include "coopnav/vision/frame_source.hpp"

namespace coopnav::vision_service {

// One sidecar line: file,t_gps_ns,deputy,head_az_rad,head_el_rad[,true_u_px,true_v_px].
struct SidecarEntry {
  std::int64_t t_gps_ns = 0;
  std::string deputy;
  Eigen::Vector2d head_azel_rad = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> truth_pixel_px;  // recorded rendered frames
};

// Keyed by file name (image folders) or frame index from 0 (videos); malformed lines are counted,
// not used. A missing file gives an empty map.
std::map<std::string, SidecarEntry> read_sidecar(const std::string& csv_path, std::uint64_t& bad_lines);

struct FeedOptions {
  std::string spec;                        // images:DIR | video:FILE | camera:N
  std::int64_t t0_gps_ns = 0;              // stamp of frame 0 when the source has none
  std::int64_t period_ns = 1'000'000'000;  // between frames without stamps
  std::function<std::int64_t()> clock;     // stamps a camera's frames
};

struct FedFrame {
  FrameInput frame;
  std::optional<Eigen::Vector2d> truth_pixel_px;
};

class FrameFeed {
 public:
  // Throws std::invalid_argument for a bad spec or a source that cannot be opened.
  explicit FrameFeed(const FeedOptions& options);
  std::optional<FedFrame> next();
  std::uint64_t read() const { return read_; }
  std::uint64_t bad_sidecar_lines() const { return bad_sidecar_lines_; }
  const std::string& source_error() const { return source_->error(); }

 private:
  std::unique_ptr<vision::FrameSource> source_;
  std::map<std::string, SidecarEntry> sidecar_;
  std::uint64_t read_ = 0, bad_sidecar_lines_ = 0;
};

struct FeedResult {
  bool source_done = false;
  std::string last_bad_frame;
  double sum_sq_truth_err_px2 = 0.0;
  std::uint64_t with_truth = 0;
};

// Each frame is searched once the clock is the association wait past its stamp; frames stamped
// after end_gps_ns end the run. keep_going: false stops it; wait: called while a frame is not due.
FeedResult run_feed(Node& node, FrameFeed& feed, std::int64_t end_gps_ns,
                    const std::function<bool()>& keep_going, const std::function<void()>& wait);

// "; camera: F frames, D detected; frames SPEC: R read, B bad (last ...), source: ..., pixel error ..."
std::string feed_summary(const Core& core, const FrameFeed& feed, const FeedResult& r,
                         const std::string& spec);

// "deputy1 N LOS (deputy1 K epochs without a baseline) ..." for the service's closing line.
std::string los_summary(const Node& node);

}  // namespace coopnav::vision_service
