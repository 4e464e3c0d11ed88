#include "coopnav/services/vision/core.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <iterator>

#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/vision/azel.hpp"
#include "coopnav/vision/pan_tilt_head.hpp"

namespace coopnav::vision_service {
namespace {

std::int64_t abs_diff(std::int64_t a, std::int64_t b) { return a > b ? a - b : b - a; }

// Beyond these a baseline or an attitude says nothing a camera can use; refused (rather than
// searched over the whole image) so that a crafted value is counted.
constexpr double kMaxBaseline_m = 1.0e5;
constexpr double kMaxVariance_m2 = 1.0e8;           // sigma 10 km
constexpr double kMaxAttitudeVariance_rad2 = 10.0;  // sigma 3 rad: no attitude at all

}  // namespace

const char* to_string(Phase p) {
  switch (p) {
    case Phase::waiting_for_attitude:
      return "waiting_for_attitude";
    case Phase::waiting_for_baseline:
      return "waiting_for_baseline";
    case Phase::searching:
      return "searching";
    case Phase::tracking:
      return "tracking";
  }
  return "?";
}

AttitudeOrReason attitude_from(const NavStateInput& n) {
  Attitude a;
  a.t_gps_ns = n.t_gps_ns;
  const auto& q = n.q_nb_wxyz;
  a.q_nb = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  if (!a.q_nb.coeffs().allFinite() || !(std::abs(a.q_nb.norm() - 1.0) < 1e-3))
    return {std::nullopt, reason::attitude_invalid};
  a.q_nb.normalize();
  a.P_att_rad2.setZero();
  // Full matrix (rows = cols = labels) or diagonal (one value per label); indices in 64 bits so that
  // a crafted column count cannot overflow them.
  const std::uint64_t n_labels = n.labels.size();
  const bool full = n.cov_cols > 1;
  if (full ? (n.cov_rows != n_labels || n.cov_cols != n_labels || n.cov_values.size() != n_labels * n_labels)
           : n.cov_values.size() != n_labels)
    return {std::nullopt, reason::attitude_covariance_invalid};
  int found = 0;
  for (std::uint64_t i = 0; i < n_labels; ++i) {
    const std::string& l = n.labels[i];
    const int k = l == "rho_n" ? 0 : l == "rho_e" ? 1 : l == "rho_d" ? 2 : -1;
    if (k < 0) continue;
    const double v = n.cov_values[full ? i * n_labels + i : i];
    if (!std::isfinite(v) || v <= 0.0 || v > kMaxAttitudeVariance_rad2 || a.P_att_rad2(k, k) != 0.0)
      return {std::nullopt, reason::attitude_covariance_invalid};
    a.P_att_rad2(k, k) = v;
    ++found;
  }
  if (found != 3) return {std::nullopt, reason::attitude_covariance_invalid};
  return {a, nullptr};
}

struct Core::Deputy {
  struct Baseline {
    Eigen::Vector3d r_sd_ned_m;
    Eigen::Matrix3d cov_m2;
  };
  std::map<std::int64_t, Baseline> baselines;  // by epoch
  std::unique_ptr<vision::DeputyTracker> tracker;
  vision::TrackState last_state = vision::TrackState::lost;
};

Core::Core(Config config, std::function<std::int64_t()> now_gps_ns)
    : config_(std::move(config)), now_(std::move(now_gps_ns)), phase_since_ns_(now_()) {}
Core::~Core() = default;

void Core::count(const char* why, const std::string& deputy) {
  ++rejections_[why];
  // Per deputy too, for a bounded number of names (a flood of invented ones stays in the totals).
  if (!deputy.empty() &&
      (deputy_rejections_.count(deputy) > 0 || deputy_rejections_.size() < 2 * config_.max_deputies))
    ++deputy_rejections_[deputy][why];
}

const char* Core::on_baseline(const BaselineInput& b) {
  const char* why = nullptr;
  const std::int64_t now = now_();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  if (b.cov_upper_m2.size() == 6) {
    const auto& u = b.cov_upper_m2;
    cov << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
  }
  if (b.deputy.empty() || b.deputy.size() > 64 || !b.r_sd_ned_m.allFinite() || b.cov_upper_m2.size() != 6 ||
      !cov.allFinite() || !(cov.diagonal().minCoeff() > 0.0) ||
      !(cov.diagonal().maxCoeff() < kMaxVariance_m2) || !(b.r_sd_ned_m.norm() > 0.0) ||
      !(b.r_sd_ned_m.norm() < kMaxBaseline_m)) {
    why = reason::baseline_invalid;
  } else if (b.t_gps_ns > now + config_.max_future_ns) {
    why = reason::from_future;
  } else if (b.t_gps_ns < now - config_.baseline_keep_ns) {
    why = reason::baseline_stale;
  } else if (newest_frame_ns_ != INT64_MIN && b.t_gps_ns < newest_frame_ns_ - config_.baseline_match_ns) {
    why = reason::baseline_late;
  } else if (!deputies_.count(b.deputy) && deputies_.size() >= config_.max_deputies) {
    why = reason::too_many_deputies;
  }
  if (why == nullptr) {
    auto& d = deputies_[b.deputy];
    if (!d) d = std::make_unique<Deputy>();
    const auto next = d->baselines.lower_bound(b.t_gps_ns);
    if (next != d->baselines.end() && next->first == b.t_gps_ns) {
      why = reason::baseline_duplicate;
    } else if ((next != d->baselines.end() && next->first - b.t_gps_ns < config_.min_baseline_spacing_ns) ||
               (next != d->baselines.begin() &&
                b.t_gps_ns - std::prev(next)->first < config_.min_baseline_spacing_ns)) {
      why = reason::baseline_flood;
    } else {
      d->baselines.emplace_hint(next, b.t_gps_ns, Deputy::Baseline{b.r_sd_ned_m, cov});
    }
  }
  if (why != nullptr) count(why, b.deputy);
  expire();
  update_phase();
  return why;
}

const char* Core::on_nav_state(const NavStateInput& n) {
  const std::int64_t now = now_();
  const char* why = nullptr;
  AttitudeOrReason a = attitude_from(n);
  if (!a.attitude)
    why = a.reason;
  else if (n.t_gps_ns > now + config_.max_future_ns)
    why = reason::from_future;
  else if (n.t_gps_ns < now - config_.attitude_keep_ns)
    why = reason::attitude_stale;
  else if (attitudes_.count(n.t_gps_ns))
    why = reason::attitude_duplicate;
  if (why != nullptr) {
    count(why);
  } else {
    attitudes_[n.t_gps_ns] = *a.attitude;
  }
  expire();
  update_phase();
  return why;
}

void Core::tick() {
  expire();
  update_phase();
}

bool Core::due(std::int64_t t_gps_ns) const { return now_() >= t_gps_ns + config_.association_wait_ns; }

// Forgets what is behind the clock: baselines (a deputy without any has left), attitudes, and
// whatever a clock jump backwards left in the future.
void Core::expire() {
  const std::int64_t now = now_();
  for (auto it = deputies_.begin(); it != deputies_.end();) {
    auto& bl = it->second->baselines;
    std::erase_if(bl, [&](const auto& kv) {
      return kv.first < now - config_.baseline_keep_ns || kv.first > now + config_.max_future_ns;
    });
    it = bl.empty() ? deputies_.erase(it) : std::next(it);
  }
  std::erase_if(attitudes_, [&](const auto& kv) { return kv.first > now + config_.max_future_ns; });
  // The newest attitude stays (extrapolated up to attitude_max_age_ns), the older ones go.
  const std::int64_t newest = attitudes_.empty() ? INT64_MIN : attitudes_.rbegin()->first;
  std::erase_if(attitudes_, [&](const auto& kv) {
    return kv.first < now - config_.attitude_keep_ns && kv.first != newest;
  });
  if (newest_frame_ns_ > now + config_.max_future_ns) newest_frame_ns_ = INT64_MIN;
}

void Core::update_phase() {
  const std::int64_t now = now_();
  Phase p = Phase::tracking;
  if (attitudes_.empty() || attitudes_.rbegin()->first < now - config_.attitude_max_age_ns) {
    p = Phase::waiting_for_attitude;
  } else if (deputies_.empty()) {
    p = Phase::waiting_for_baseline;
  } else {
    p = Phase::searching;
    for (const auto& [id, d] : deputies_)
      if (d->last_state == vision::TrackState::tracking || d->last_state == vision::TrackState::reacquired)
        p = Phase::tracking;
  }
  if (p != phase_) {
    phase_ = p;
    phase_since_ns_ = now;
  }
}

std::vector<std::string> Core::deputies() const {
  std::vector<std::string> out;
  for (const auto& [id, d] : deputies_) out.push_back(id);
  return out;
}

// The attitude at t: slerp between the nav/states bracketing it, else the nearest one, with its
// covariance grown by the attitude-rate bound over the time it is extrapolated.
std::optional<Attitude> Core::attitude_at(std::int64_t t_ns) const {
  if (attitudes_.empty()) return std::nullopt;
  const auto hi = attitudes_.lower_bound(t_ns);
  if (hi == attitudes_.end()) {
    Attitude a = std::prev(hi)->second;
    if (t_ns - a.t_gps_ns > config_.attitude_max_age_ns) return std::nullopt;
    const double grown_rad =
        config_.attitude_rate_bound_radps * static_cast<double>(t_ns - a.t_gps_ns) * 1e-9;
    a.P_att_rad2.diagonal().array() += grown_rad * grown_rad;
    return a;
  }
  if (hi == attitudes_.begin() || hi->first == t_ns) {
    if (hi->first - t_ns > config_.attitude_max_age_ns) return std::nullopt;
    return hi->second;
  }
  const Attitude& a = std::prev(hi)->second;
  const Attitude& b = hi->second;
  const double f = static_cast<double>(t_ns - a.t_gps_ns) / static_cast<double>(b.t_gps_ns - a.t_gps_ns);
  Attitude r;
  r.t_gps_ns = t_ns;
  r.q_nb = a.q_nb.slerp(f, b.q_nb).normalized();
  r.P_att_rad2 = a.P_att_rad2.cwiseMax(b.P_att_rad2);
  return r;
}

vision::CameraModel Core::view_camera(const Eigen::Vector2d& head_azel_rad) const {
  vision::CameraModel view = config_.camera;
  const Eigen::Matrix3d R_head = vision::head_rotation(core::unit_from_azimuth_elevation(head_azel_rad));
  const Eigen::Matrix3d& C_cv_crf = vision::C_cv_crf();
  view.C_bc_cv = C_cv_crf * R_head.transpose() * C_cv_crf.transpose() * config_.camera.C_bc_cv;
  return view;
}

std::optional<Eigen::Vector2d> Core::aim(const std::string& deputy, std::int64_t t_gps_ns) {
  expire();
  const auto d = deputies_.find(deputy);
  const Deputy::Baseline* best = nullptr;
  if (d != deputies_.end()) {
    std::int64_t best_dt = config_.baseline_match_ns + 1;
    for (const auto& [t, bl] : d->second->baselines)
      if (abs_diff(t, t_gps_ns) < best_dt) best_dt = abs_diff(t, t_gps_ns), best = &bl;
  }
  if (best == nullptr) {
    count(reason::no_baseline, deputy);
    return std::nullopt;
  }
  const auto att = attitude_at(t_gps_ns);
  if (!att) {
    count(reason::no_attitude, deputy);
    return std::nullopt;
  }
  // Eq. (5): r_cd^c = C_b^c (C_n^b r_sd^n - r_sc^b), in the chief's CRF.
  const Eigen::Matrix3d C_bc_crf = vision::C_cv_crf().transpose() * config_.camera.C_bc_cv;
  return core::azimuth_elevation_rad(C_bc_crf *
                                     (att->q_nb.conjugate() * best->r_sd_ned_m - config_.camera.r_sc_b_m));
}

bool Core::associated(const std::string& deputy, std::int64_t t_gps_ns) {
  expire();
  const auto d = deputies_.find(deputy);
  if (d != deputies_.end()) {
    const auto it = d->second->baselines.lower_bound(t_gps_ns - config_.baseline_match_ns);
    if (it != d->second->baselines.end() && it->first <= t_gps_ns + config_.baseline_match_ns) return true;
  }
  count(reason::no_baseline, deputy);
  return false;
}

FrameOutcome Core::process(const FrameInput& frame) {
  FrameOutcome out;
  const std::string name = frame.name.empty() ? "frame " + std::to_string(frame.index) : frame.name;
  const vision::Image& im = frame.image;
  if (!im.consistent() || im.format != vision::PixelFormat::mono8 || im.width != config_.camera.width_px ||
      im.height != config_.camera.height_px) {
    out.bad_frame = name + ": frame is " + std::to_string(im.width) + "x" + std::to_string(im.height) + " " +
                    vision::to_string(im.format) + ", the camera " + std::to_string(config_.camera.width_px) +
                    "x" + std::to_string(config_.camera.height_px) + " mono8";
    ++stats_.bad_frames;
    count(reason::bad_frame);
    return out;
  }
  const std::int64_t t_ns = frame.t_gps_ns + config_.camera.time_offset_ns;
  expire();
  std::vector<std::string> deputies = frame.deputies;
  if (deputies.empty()) {
    for (const auto& [id, d] : deputies_) {
      for (auto it = d->baselines.lower_bound(t_ns - config_.baseline_match_ns);
           it != d->baselines.end() && it->first <= t_ns + config_.baseline_match_ns; ++it) {
        deputies.push_back(id);
        break;
      }
    }
    if (deputies.empty()) count(reason::no_baseline);
  }
  const Eigen::Vector2d head = frame.head_azel_rad.value_or(Eigen::Vector2d::Zero());
  const Eigen::Matrix3d R_head = vision::head_rotation(core::unit_from_azimuth_elevation(head));
  const vision::CameraModel view = view_camera(head);
  const std::uint64_t frame_index = frame_counter_++;
  for (const std::string& id : deputies) {
    // The nearest baseline and the attitude at the frame's epoch, as aim() finds them.
    const auto d = deputies_.find(id);
    const Deputy::Baseline* best = nullptr;
    if (d != deputies_.end()) {
      std::int64_t best_dt = config_.baseline_match_ns + 1;
      for (auto it = d->second->baselines.lower_bound(t_ns - config_.baseline_match_ns);
           it != d->second->baselines.end() && it->first <= t_ns + config_.baseline_match_ns; ++it)
        if (abs_diff(it->first, t_ns) < best_dt) best_dt = abs_diff(it->first, t_ns), best = &it->second;
    }
    if (best == nullptr) {
      count(reason::no_baseline, id);
      continue;
    }
    const auto att = attitude_at(t_ns);
    if (!att) {
      count(reason::no_attitude, id);
      continue;
    }
    Deputy& dep = *d->second;
    if (!dep.tracker) dep.tracker = std::make_unique<vision::DeputyTracker>(view, config_.tracker);
    dep.tracker->set_extrinsics(view.C_bc_cv);
    vision::DeputyPrediction p;
    p.deputy_id = 1;  // one tracker per deputy: each deputy may have its own head pointing
    p.r_sd_ned_m = best->r_sd_ned_m;
    p.P_r_sd_ned_m2 = best->cov_m2;
    p.q_nb = att->q_nb;
    p.P_att_rad2 = att->P_att_rad2;
    p.span_m = config_.deputy_span_m;
    ++stats_.frames_searched;
    const vision::FrameResult r = dep.tracker->process(im, t_ns, {p});
    if (!r.ok()) {  // the frame, not the deputy
      out.bad_frame = name + ": " + r.error;
      ++stats_.bad_frames;
      count(reason::bad_frame);
      break;
    }
    const vision::DeputyObservation* o = r.observations.empty() ? nullptr : &r.observations.front();
    dep.last_state = o != nullptr ? o->state : vision::TrackState::lost;
    if (o == nullptr || !o->measured) {
      const std::string why = o == nullptr ? "no observation" : o->reason;
      out.missed.emplace_back(id, why);
      ++stats_.miss_reasons[why];
      count(reason::no_detection, id);
      continue;
    }
    const vision::ChiefAzEl chief = vision::azel_in_chief_crf(R_head, o->azel, o->cov_azel_rad2);
    LosOutput los;
    los.deputy = id;
    los.camera = config_.camera_id;
    los.t_gps_ns = t_ns;
    los.pixel_px = o->pixel_px;
    los.cov_px2 = o->cov_px2;
    los.az_rad = chief.azel_rad.x();
    los.el_rad = chief.azel_rad.y();
    los.u_los_crf = core::unit_from_azimuth_elevation(chief.azel_rad);  // eq. (9) inverted
    los.cov_azel_rad2 = chief.cov_rad2;
    los.score = o->score;
    los.state = o->state;
    los.blob_size_px = config_.deputy_span_m * view.fx_px / std::max(1e-3, best->r_sd_ned_m.norm());
    los.frame_index = frame_index;
    ++stats_.detected;
    out.los.push_back(std::move(los));
  }
  newest_frame_ns_ = std::max(newest_frame_ns_, t_ns);
  update_phase();
  return out;
}

}  // namespace coopnav::vision_service
