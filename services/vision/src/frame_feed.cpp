#include "coopnav/services/vision/frame_feed.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace coopnav::vision_service {

std::map<std::string, SidecarEntry> read_sidecar(const std::string& csv_path, std::uint64_t& bad_lines) {
  std::map<std::string, SidecarEntry> out;
  std::ifstream in(csv_path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string file, t, deputy, az, el, tu, tv;
    if (!std::getline(ss, file, ',') || !std::getline(ss, t, ',') || !std::getline(ss, deputy, ',') ||
        !std::getline(ss, az, ',') || !std::getline(ss, el, ',')) {
      ++bad_lines;
      continue;
    }
    try {
      SidecarEntry e;
      std::size_t used = 0;
      e.t_gps_ns = std::stoll(t, &used);
      if (used != t.size()) throw std::invalid_argument(t);
      e.deputy = deputy;
      e.head_azel_rad = {std::stod(az), std::stod(el)};
      if (!e.head_azel_rad.allFinite()) throw std::invalid_argument(az);
      if (std::getline(ss, tu, ',') && std::getline(ss, tv))
        e.truth_pixel_px = Eigen::Vector2d(std::stod(tu), std::stod(tv));
      out[file] = e;
    } catch (const std::exception&) {
      ++bad_lines;
    }
  }
  return out;
}

FrameFeed::FrameFeed(const FeedOptions& o) {
  const auto colon = o.spec.find(':');
  const std::string kind = o.spec.substr(0, colon),
                    arg = colon == std::string::npos ? "" : o.spec.substr(colon + 1);
  if (kind == "images" && !arg.empty()) {
    source_ = vision::make_image_folder_source(arg, o.t0_gps_ns, o.period_ns);
    sidecar_ = read_sidecar((std::filesystem::path(arg) / "frames.csv").string(), bad_sidecar_lines_);
  } else if (kind == "video" && !arg.empty()) {
    source_ = vision::make_video_source(arg, o.t0_gps_ns, o.period_ns);
    sidecar_ = read_sidecar(arg + ".csv", bad_sidecar_lines_);
  } else if (kind == "camera" && !arg.empty() && arg.size() < 4 &&
             arg.find_first_not_of("0123456789") == std::string::npos) {
    source_ = vision::make_camera_source(std::stoi(arg), o.clock);
  } else {
    throw std::invalid_argument("--frames '" + o.spec +
                                "': expected render, images:DIR, video:FILE or camera:N");
  }
  if (!source_->error().empty() && source_->error() != "end of stream")
    throw std::invalid_argument("--frames " + o.spec + ": " + source_->error());
}

std::optional<FedFrame> FrameFeed::next() {
  std::optional<vision::Frame> f = source_->next();
  if (!f) return std::nullopt;
  ++read_;
  FedFrame out;
  out.frame.image = std::move(f->image);
  out.frame.t_gps_ns = f->t_gps_ns;
  out.frame.index = f->index;
  out.frame.name = f->name;
  // A frame the sidecar lists shows its deputy with the head at the listed pointing; any other is
  // the body-fixed camera, searched for every deputy with a baseline.
  const std::string key = f->name.empty() ? std::to_string(f->index) : f->name;
  if (const auto it = sidecar_.find(key); it != sidecar_.end()) {
    out.frame.t_gps_ns = it->second.t_gps_ns;
    out.frame.deputies = {it->second.deputy};
    out.frame.head_azel_rad = it->second.head_azel_rad;
    out.truth_pixel_px = it->second.truth_pixel_px;
  }
  return out;
}

FeedResult run_feed(Node& node, FrameFeed& feed, std::int64_t end_gps_ns,
                    const std::function<bool()>& keep_going, const std::function<void()>& wait) {
  FeedResult r;
  std::optional<FedFrame> pending;
  while (keep_going()) {
    if (!pending && !(pending = feed.next())) {
      r.source_done = true;
      break;
    }
    // A frame of the wrong size or type is refused at once; a good one waits until it is due.
    const vision::Image& im = pending->frame.image;
    const vision::CameraModel& cam = node.core().config().camera;
    const bool fits = im.consistent() && im.width == cam.width_px && im.height == cam.height_px;
    if (fits && pending->frame.t_gps_ns > end_gps_ns) break;  // past the run
    if (fits && !node.core().due(pending->frame.t_gps_ns)) {
      node.step();
      wait();
      continue;
    }
    const FrameOutcome out = node.process(pending->frame);
    if (!out.bad_frame.empty()) r.last_bad_frame = out.bad_frame;
    if (pending->truth_pixel_px) {
      for (const LosOutput& los : out.los) {
        r.sum_sq_truth_err_px2 += (los.pixel_px - *pending->truth_pixel_px).squaredNorm();
        ++r.with_truth;
      }
    }
    pending.reset();
  }
  return r;
}

std::string feed_summary(const Core& core, const FrameFeed& feed, const FeedResult& r,
                         const std::string& spec) {
  const CoreStats& st = core.stats();
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "; camera: %llu frames, %llu detected; frames %s: %llu read, %llu bad%s%s%s, source: %s",
                static_cast<unsigned long long>(st.frames_searched),
                static_cast<unsigned long long>(st.detected), spec.c_str(),
                static_cast<unsigned long long>(feed.read()), static_cast<unsigned long long>(st.bad_frames),
                r.last_bad_frame.empty() ? "" : " (last ", r.last_bad_frame.c_str(),
                r.last_bad_frame.empty() ? "" : ")",
                r.source_done ? feed.source_error().c_str() : "stopped before its end");
  std::string out = buf;
  if (r.with_truth > 0) {
    std::snprintf(buf, sizeof buf, ", pixel error RMS %.3f px against frames.csv truth (%llu)",
                  std::sqrt(r.sum_sq_truth_err_px2 / static_cast<double>(r.with_truth)),
                  static_cast<unsigned long long>(r.with_truth));
    out += buf;
  }
  if (feed.bad_sidecar_lines() > 0)
    out += ", " + std::to_string(feed.bad_sidecar_lines()) + " malformed frames.csv lines";
  return out;
}

std::string los_summary(const Node& node) {
  std::string s;
  char buf[160];
  for (const auto& [id, n] : node.published()) {
    std::snprintf(buf, sizeof buf, " %s %llu LOS", id.c_str(), static_cast<unsigned long long>(n));
    s += buf;
  }
  const auto& per_deputy = node.core().deputy_rejections();
  for (const auto& [why, text] : {std::pair{reason::no_baseline, "epochs without a baseline"},
                                  std::pair{reason::no_attitude, "epochs before the first nav/state"},
                                  std::pair{reason::no_detection, "frames without a detection"}}) {
    for (const auto& [id, counts] : per_deputy) {
      if (const auto it = counts.find(why); it != counts.end()) {
        std::snprintf(buf, sizeof buf, " (%s %llu %s)", id.c_str(),
                      static_cast<unsigned long long>(it->second), text);
        s += buf;
      }
    }
  }
  return s;
}

}  // namespace coopnav::vision_service
