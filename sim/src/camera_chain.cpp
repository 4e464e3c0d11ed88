#include "coopnav/sim/camera_chain.hpp"

#include <cmath>

#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/vision/azel.hpp"
#include "coopnav/vision/pan_tilt_head.hpp"
#include "coopnav/vision/renderer.hpp"
#include "coopnav/vision/tracker.hpp"

namespace coopnav::sim {
namespace {

constexpr int kViewPx = 320;
constexpr double kSpan_m = 0.65;  // deputy rotor tip to tip

}  // namespace

struct CameraChain::Impl {
  const Scenario& s;
  Eigen::Matrix3d C_bc;  // body -> chief CRF
  vision::CameraModel view;
  vision::FrameRenderer renderer;
  std::map<std::string, std::unique_ptr<vision::DeputyTracker>> trackers;
  vision::RenderedFrame frame;
  std::int64_t t0_ns;
  std::int64_t frame_index = 0;
  Eigen::Vector2d head_azel_rad = Eigen::Vector2d::Zero();

  static vision::CameraModel make_view(const Scenario& sc) {
    vision::CameraModel c;
    const double ifov_rad = core::deg_to_rad(sc.cooperative.camera_sigma_deg);
    c.fx_px = c.fy_px = 1.0 / ifov_rad;
    c.cx_px = c.cy_px = 0.5 * (kViewPx - 1);
    c.width_px = c.height_px = kViewPx;
    c.r_sc_b_m = sc.cooperative.r_sc_b_m;
    return c;
  }
  static vision::RendererParams renderer_params(std::uint64_t seed) {
    vision::RendererParams p;
    p.seed = seed * 104729 + 3;
    p.cloud_cover = 0.3;
    return p;
  }

  Impl(const Scenario& sc, std::uint64_t seed)
      : s(sc),
        C_bc(camera_C_bc(sc.cooperative)),
        view(make_view(sc)),
        renderer(view, renderer_params(seed)),
        t0_ns(gnss::gps_time_from_week_tow(sc.gps_week, sc.start_tow_s)) {}
};

CameraChain::CameraChain(const Scenario& s, std::uint64_t seed) : impl_(std::make_unique<Impl>(s, seed)) {}
CameraChain::~CameraChain() = default;

bool CameraChain::measure(CooperativeMeasurement& m, const Eigen::Quaterniond& q_nb_est,
                          const Eigen::Matrix3d& P_att_rad2) {
  Impl& im = *impl_;
  ++stats_.frames;
  const Eigen::Vector3d& r_sc_b = im.s.cooperative.r_sc_b_m;
  // Point the head at the predicted LOS (baseline + attitude estimate).
  const Eigen::Vector3d u_c_pred = im.C_bc * (q_nb_est.conjugate() * m.r_sd_ned_m - r_sc_b);
  const Eigen::Matrix3d R_head = vision::head_rotation(u_c_pred);
  im.head_azel_rad = core::azimuth_elevation_rad(u_c_pred);
  im.view.C_bc_cv = vision::C_cv_crf() * R_head.transpose() * im.C_bc;

  // The frame, rendered from truth.
  const TruthState x = truth_at(*im.s.chief().path, im.s.origin, m.t_s);
  const Eigen::Vector3d r_cd_b_true = x.q_nb.conjugate() * m.true_r_sd_ned_m - r_sc_b;
  vision::RenderDeputy d;
  d.deputy_id = 1;
  d.r_cd_cv_m = im.view.C_bc_cv * r_cd_b_true;
  d.span_m = kSpan_m;
  d.yaw_rad = 0.3 + 0.05 * m.t_s;
  d.darkness = 0.6;
  im.renderer.render_into(im.frame, im.frame_index++, {d});
  const std::int64_t t_ns = im.t0_ns + static_cast<std::int64_t>(std::llround(m.t_s * 1e9));
  if (!detect(m, q_nb_est, P_att_rad2, im.frame.image, t_ns, R_head)) return false;
  last_.size_px = im.frame.truth.front().size_px;
  last_.truth_pixel_px = im.frame.truth.front().pixel_px;
  const Eigen::Vector2d ae(m.az_rad, m.el_rad);
  const Eigen::Vector2d e_px = last_.pixel_px - im.frame.truth.front().pixel_px;
  stats_.sum_sq_pixel_err_px2 += e_px.squaredNorm();
  stats_.sum_nees_px += e_px.dot(last_.cov_px2.ldlt().solve(e_px));
  Eigen::Vector2d e_los = ae - core::azimuth_elevation_rad(im.C_bc * r_cd_b_true);
  e_los.x() = core::wrap_pi(e_los.x());
  stats_.sum_sq_los_err_rad2 += e_los.squaredNorm();
  return true;
}

bool CameraChain::measure_frame(CooperativeMeasurement& m, const Eigen::Quaterniond& q_nb_est,
                                const Eigen::Matrix3d& P_att_rad2, const vision::Image& frame,
                                std::int64_t t_frame_ns, const Eigen::Vector2d& head_azel_rad) {
  Impl& im = *impl_;
  ++stats_.frames;
  ++im.frame_index;
  im.head_azel_rad = head_azel_rad;
  const Eigen::Matrix3d R_head = vision::head_rotation(core::unit_from_azimuth_elevation(head_azel_rad));
  im.view.C_bc_cv = vision::C_cv_crf() * R_head.transpose() * im.C_bc;
  return detect(m, q_nb_est, P_att_rad2, frame, t_frame_ns, R_head);
}

const vision::Image& CameraChain::last_image() const { return impl_->frame.image; }
const Eigen::Vector2d& CameraChain::last_head_azel_rad() const { return impl_->head_azel_rad; }
int CameraChain::view_size_px() const { return kViewPx; }

// The tracker on `frame` (head at R_head, im.view.C_bc_cv already set); fills last_ and m.
bool CameraChain::detect(CooperativeMeasurement& m, const Eigen::Quaterniond& q_nb_est,
                         const Eigen::Matrix3d& P_att_rad2, const vision::Image& frame, std::int64_t t_ns,
                         const Eigen::Matrix3d& R_head) {
  Impl& im = *impl_;
  auto& tracker = im.trackers[m.deputy_id];
  if (!tracker) tracker = std::make_unique<vision::DeputyTracker>(im.view);
  tracker->set_extrinsics(im.view.C_bc_cv);

  vision::DeputyPrediction p;
  p.deputy_id = 1;
  p.r_sd_ned_m = m.r_sd_ned_m;
  p.P_r_sd_ned_m2 = m.cov_r_sd_ned_m2;
  p.q_nb = q_nb_est;
  p.P_att_rad2 = P_att_rad2;
  p.span_m = kSpan_m;
  const vision::FrameResult r = tracker->process(frame, t_ns, {p});
  last_ = CameraObservation{};
  last_.frame_index = im.frame_index - 1;
  if (!r.ok() || r.observations.empty() || !r.observations.front().measured) {
    ++stats_.missed;
    last_.reason = !r.ok()                  ? r.error
                   : r.observations.empty() ? "no observation"
                                            : r.observations.front().reason;
    if (r.ok() && !r.observations.empty()) last_.state = r.observations.front().state;
    return false;
  }
  const vision::DeputyObservation& o = r.observations.front();
  last_.measured = true;
  last_.pixel_px = o.pixel_px;
  last_.cov_px2 = o.cov_px2;
  last_.score = o.score;
  last_.state = o.state;
  const vision::ChiefAzEl chief = vision::azel_in_chief_crf(R_head, o.azel, o.cov_azel_rad2);
  m.az_rad = chief.azel_rad.x();
  m.el_rad = chief.azel_rad.y();
  m.cov_azel_rad2 = chief.cov_rad2;
  ++stats_.measured;
  return true;
}

}  // namespace coopnav::sim
