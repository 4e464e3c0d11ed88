#include "coopnav/vision/search_window.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/core/rotation.hpp"

namespace coopnav::vision {
namespace {

std::optional<Eigen::Vector2d> project(const CameraModel& cam, const Eigen::Matrix3d& C_bn,
                                       const Eigen::Vector3d& r_sd_ned, const Eigen::Vector3d& rho) {
  const Eigen::Vector3d r_cd_b =
      C_bn * (Eigen::Matrix3d::Identity() - core::skew(rho)) * r_sd_ned - cam.r_sc_b_m;
  return pixel_from_los(cam, cam.C_bc_cv * r_cd_b);
}

}  // namespace

SearchWindow predict_search_window(const CameraModel& cam, const DeputyPrediction& p, double sigma_scale,
                                   int min_half_px) {
  SearchWindow w;
  if (!p.r_sd_ned_m.allFinite() || !p.P_r_sd_ned_m2.allFinite() || !p.q_nb.coeffs().allFinite() ||
      !p.P_att_rad2.allFinite() || !std::isfinite(p.span_m) || p.span_m <= 0.0 || p.q_nb.norm() < 0.5) {
    w.error = "non-finite or invalid prediction";
    return w;
  }
  const Eigen::Matrix3d C_bn = p.q_nb.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3d r_cd_cv = cam.C_bc_cv * (C_bn * p.r_sd_ned_m - cam.r_sc_b_m);
  w.range_m = r_cd_cv.norm();
  const auto px = project(cam, C_bn, p.r_sd_ned_m, Eigen::Vector3d::Zero());
  if (!px || w.range_m < 1e-3) {
    w.error = "deputy is behind the camera";
    return w;
  }
  w.predicted_px = *px;
  w.expected_size_px = p.span_m * cam.fx_px / w.range_m;
  // Central differences over the baseline (1 mm) and the attitude error (1 urad).
  Eigen::Matrix<double, 2, 3> J_r, J_rho;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dr = Eigen::Vector3d::Zero(), da = Eigen::Vector3d::Zero();
    dr[k] = 1e-3;
    da[k] = 1e-6;
    const auto rp = project(cam, C_bn, p.r_sd_ned_m + dr, Eigen::Vector3d::Zero());
    const auto rm = project(cam, C_bn, p.r_sd_ned_m - dr, Eigen::Vector3d::Zero());
    const auto ap = project(cam, C_bn, p.r_sd_ned_m, da);
    const auto am = project(cam, C_bn, p.r_sd_ned_m, -da);
    if (!rp || !rm || !ap || !am) {
      w.error = "deputy at the edge of the camera's hemisphere";
      return w;
    }
    J_r.col(k) = (*rp - *rm) / 2e-3;
    J_rho.col(k) = (*ap - *am) / 2e-6;
  }
  w.cov_px2 = J_r * p.P_r_sd_ned_m2 * J_r.transpose() + J_rho * p.P_att_rad2 * J_rho.transpose();
  w.in_view = in_image(cam, w.predicted_px);
  const double margin = w.expected_size_px + 4.0;
  // Half-widths bounded in floating point before the conversion: a crafted covariance (finite but
  // huge, or overflowing to inf or NaN in the products above) would not fit an int. A window wider
  // than the image is the whole image.
  const double max_half_px = 2.0 * std::max(cam.width_px, cam.height_px) + 1.0;
  const auto half = [&](double variance_px2) {
    const double h = std::ceil(sigma_scale * std::sqrt(variance_px2) + margin);
    return std::max(min_half_px,
                    static_cast<int>(std::isnan(h) ? max_half_px : std::clamp(h, 0.0, max_half_px)));
  };
  const int hx = half(w.cov_px2(0, 0));
  const int hy = half(w.cov_px2(1, 1));
  const int cx = static_cast<int>(std::lround(std::clamp(w.predicted_px.x(), -1e6, 1e6)));
  const int cy = static_cast<int>(std::lround(std::clamp(w.predicted_px.y(), -1e6, 1e6)));
  const int x0 = std::max(0, cx - hx), y0 = std::max(0, cy - hy);
  const int x1 = std::min(cam.width_px, cx + hx + 1), y1 = std::min(cam.height_px, cy + hy + 1);
  w.window = {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
  return w;
}

}  // namespace coopnav::vision
