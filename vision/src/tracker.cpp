#include "coopnav/vision/tracker.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/vision/association.hpp"
#include "coopnav/vision/temporal_background.hpp"

namespace coopnav::vision {

const char* to_string(TrackState s) {
  switch (s) {
    case TrackState::tracking:
      return "tracking";
    case TrackState::reacquired:
      return "reacquired";
    case TrackState::coasting:
      return "coasting";
    case TrackState::lost:
      return "lost";
  }
  return "unknown";
}

DeputyTracker::DeputyTracker(const CameraModel& camera, const TrackerParams& params)
    : camera_(camera), params_(params), detector_(params.detector) {}
DeputyTracker::~DeputyTracker() = default;

TrackState DeputyTracker::state(int id) const {
  const auto it = tracks_.find(id);
  return it == tracks_.end() ? TrackState::lost : it->second.state;
}

FrameResult DeputyTracker::process(const Image& frame, std::int64_t t_frame_ns,
                                   const std::vector<DeputyPrediction>& predictions,
                                   const TemporalBackground* background) {
  FrameResult out;
  if (frame.empty() || !frame.consistent()) {
    out.error = "empty or inconsistent frame";
    return out;
  }
  if (frame.format != PixelFormat::mono8) {
    out.error = std::string("unsupported pixel format ") + to_string(frame.format) + " (mono8 expected)";
    return out;
  }
  if (frame.width != camera_.width_px || frame.height != camera_.height_px) {
    out.error = "frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                ", the camera " + std::to_string(camera_.width_px) + "x" + std::to_string(camera_.height_px);
    return out;
  }
  const std::int64_t t_ns = t_frame_ns + camera_.time_offset_ns;
  const std::size_t n = predictions.size();
  std::vector<SearchWindow> windows(n);
  std::vector<Detection> pool;
  bool need_full_frame = false;
  double full_frame_size = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Track& t = tracks_[predictions[i].deputy_id];
    if (t.state == TrackState::lost && params_.lost_attitude_sigma_rad > 0.0) {
      DeputyPrediction widened = predictions[i];
      widened.P_att_rad2.diagonal().array() +=
          params_.lost_attitude_sigma_rad * params_.lost_attitude_sigma_rad;
      windows[i] = predict_search_window(camera_, widened, params_.window_sigma_scale);
    } else {
      windows[i] = predict_search_window(camera_, predictions[i], params_.window_sigma_scale);
    }
    const SearchWindow& w = windows[i];
    if (!w.ok() || !w.in_view) continue;
    if (t.state == TrackState::lost && params_.full_frame_when_lost && background == nullptr) {
      need_full_frame = true;
      full_frame_size = std::max(full_frame_size, w.expected_size_px);
      continue;
    }
    detector_.detect(frame, w.window, w.expected_size_px, scratch_, background);
    if (!scratch_.ok()) continue;
    for (const Detection& d : scratch_.detections) {
      // Overlapping windows find the same blob twice.
      const bool dup = std::any_of(pool.begin(), pool.end(), [&](const Detection& q) {
        return (q.pixel_px - d.pixel_px).norm() < 1.0;
      });
      if (!dup) pool.push_back(d);
    }
  }
  if (need_full_frame) {
    out.full_frame_search = true;
    detector_.detect_full_frame(frame, full_frame_size, scratch_);
    if (scratch_.ok())
      for (const Detection& d : scratch_.detections)
        if (std::none_of(pool.begin(), pool.end(),
                         [&](const Detection& q) { return (q.pixel_px - d.pixel_px).norm() < 1.0; }))
          pool.push_back(d);
  }
  out.detections = static_cast<int>(pool.size());

  // Global assignment over the deputies in view.
  const double infeasible = 1e12;
  Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(n),
                                                   static_cast<Eigen::Index>(pool.size()), infeasible);
  for (std::size_t i = 0; i < n; ++i) {
    const SearchWindow& w = windows[i];
    if (!w.ok() || !w.in_view) continue;
    for (std::size_t j = 0; j < pool.size(); ++j) {
      const double d2 = mahalanobis2(pool[j].pixel_px, pool[j].cov_px2, w.predicted_px, w.cov_px2);
      if (d2 <= params_.gate_chi2) cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = d2;
    }
  }
  const std::vector<int> assigned = assign_global(cost, params_.gate_chi2, infeasible);

  out.observations.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    DeputyObservation& o = out.observations[i];
    o.deputy_id = predictions[i].deputy_id;
    o.t_gps_ns = t_ns;
    Track& t = tracks_[o.deputy_id];
    const SearchWindow& w = windows[i];
    const int j = assigned[i];
    if (w.ok() && w.in_view && j >= 0) {
      const Detection& d = pool[static_cast<std::size_t>(j)];
      const auto m = azel_from_pixel(camera_, d.pixel_px, d.cov_px2);
      if (m) {
        o.measured = true;
        o.pixel_px = d.pixel_px;
        o.cov_px2 = d.cov_px2;
        o.azel = m->azel;
        o.cov_azel_rad2 = m->cov_rad2;
        o.score = d.score;
        o.state = t.state == TrackState::lost ? TrackState::reacquired : TrackState::tracking;
        t.misses = 0;
        t.state = o.state;
        continue;
      }
    }
    if (!w.ok()) {
      o.reason = w.error;
      t.misses = params_.frames_to_lost;
    } else if (!w.in_view) {
      o.reason = "predicted outside the field of view";
      t.misses = params_.frames_to_lost;
    } else {
      o.reason = "no detection within the gate";
      t.misses = std::min(t.misses + 1, 1 << 20);
    }
    t.state = t.misses >= params_.frames_to_lost ? TrackState::lost : TrackState::coasting;
    o.state = t.state;
  }
  return out;
}

}  // namespace coopnav::vision
