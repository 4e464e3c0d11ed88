#include "coopnav/estimator/alignment.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/estimator/earth.hpp"
#include "coopnav/estimator/imu_grade.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

std::optional<Levelling> level_from_specific_force(const Eigen::Vector3d& f) {
  // Static: f = C_n^b [0 0 -g] = g [sin(pitch), -sin(roll) cos(pitch), -cos(roll) cos(pitch)].
  if (!f.allFinite()) return std::nullopt;
  const double norm = f.norm();
  if (norm < 0.5 * kStandardGravity_mps2 || norm > 1.5 * kStandardGravity_mps2) return std::nullopt;
  Levelling l;
  l.roll_rad = std::atan2(-f.y(), -f.z());
  l.pitch_rad = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  return l;
}

std::optional<StaticAlignment> align_static(std::span<const ImuSample> samples, double lat_rad,
                                            double true_heading_rad) {
  if (samples.empty() || !std::isfinite(true_heading_rad) || !std::isfinite(lat_rad)) return std::nullopt;
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  int n = 0;
  for (const ImuSample& s : samples) {
    if (!s.specific_force_b_mps2.allFinite() || !s.angular_rate_b_radps.allFinite()) continue;
    f += s.specific_force_b_mps2;
    w += s.angular_rate_b_radps;
    ++n;
  }
  if (n == 0) return std::nullopt;
  f /= n;
  w /= n;
  const auto level = level_from_specific_force(f);
  if (!level) return std::nullopt;
  StaticAlignment a;
  a.q_nb = q_nb_from_euler_321(true_heading_rad, level->pitch_rad, level->roll_rad);
  a.gyro_bias_b_radps = w - a.q_nb.conjugate() * earth::earth_rate_ned_radps(lat_rad);
  a.mean_specific_force_b_mps2 = f;
  a.samples = n;
  return a;
}

HeadingFit heading_from_cooperative(std::span<const CooperativeHeadingObs> obs, const Levelling& level,
                                    const Eigen::Matrix3d& C_bc, const Eigen::Vector3d& r_sc_b_m,
                                    const HeadingFitOptions& options) {
  HeadingFit fit;
  auto refuse = [&fit](std::string_view why) {
    fit.ok = false;
    fit.reason = why;
    return fit;
  };
  if (obs.empty()) return refuse("no cooperative measurements");
  if (!std::isfinite(level.pitch_rad) || !std::isfinite(level.roll_rad) || !C_bc.allFinite() || !r_sc_b_m.allFinite())
    return refuse("non-finite levelling or camera mounting");
  // C_level = R_y(pitch) R_x(roll): body to the heading-free level frame (C_b^n at heading 0).
  const Eigen::Matrix3d C_level = q_nb_from_euler_321(0.0, level.pitch_rad, level.roll_rad).toRotationMatrix();
  double sum_w = 0.0, sum_sin = 0.0, sum_cos = 0.0;
  int n_used = 0;
  bool any_vertical = false;
  for (const CooperativeHeadingObs& o : obs) {
    if (!std::isfinite(o.az_rad) || !std::isfinite(o.el_rad) || !o.r_sd_ned_m.allFinite() ||
        !std::isfinite(o.sigma_los_rad) || !std::isfinite(o.sigma_baseline_m) || !(o.sigma_los_rad > 0.0) ||
        !(o.sigma_baseline_m >= 0.0))
      return refuse("non-finite or non-positive cooperative input");
    const double range_sd_m = o.r_sd_ned_m.norm();
    if (range_sd_m < options.min_baseline_m) return refuse("baseline shorter than min_baseline_m");
    // Eq. (9) inverted: u^c = [cos El cos Az, cos El sin Az, -sin El].
    const Eigen::Vector3d u_c(std::cos(o.el_rad) * std::cos(o.az_rad), std::cos(o.el_rad) * std::sin(o.az_rad),
                              -std::sin(o.el_rad));
    const Eigen::Vector3d u_b = C_bc.transpose() * u_c;
    const double a = r_sc_b_m.dot(u_b);
    const double disc = a * a - r_sc_b_m.squaredNorm() + range_sd_m * range_sd_m;
    if (!(disc >= 0.0)) return refuse("camera lever arm longer than the baseline");
    const double range_cd_m = -a + std::sqrt(disc);
    if (!(range_cd_m > 0.0)) return refuse("deputy behind the camera lever arm");
    const Eigen::Vector3d v = C_level * (r_sc_b_m + range_cd_m * u_b);
    const Eigen::Vector2d v_h = v.head<2>(), n_h = o.r_sd_ned_m.head<2>();
    const double c = std::min(v_h.norm() / v.norm(), n_h.norm() / range_sd_m);
    if (!(c >= options.min_horizontal_fraction)) {
      any_vertical = true;
      continue;
    }
    const double norms = v_h.norm() * n_h.norm();
    const double s_psi = (v_h.x() * n_h.y() - v_h.y() * n_h.x()) / norms;  // R_z(psi) v_h = n_h
    const double c_psi = v_h.dot(n_h) / norms;
    const double sigma2 =
        (o.sigma_los_rad * o.sigma_los_rad + o.sigma_baseline_m * o.sigma_baseline_m / (range_sd_m * range_sd_m)) /
        (c * c);
    const double w = 1.0 / sigma2;
    sum_w += w;
    sum_sin += w * s_psi;
    sum_cos += w * c_psi;
    ++n_used;
  }
  if (n_used == 0)
    return refuse(any_vertical ? "every LOS too close to the vertical (no horizontal component)"
                               : "no usable cooperative measurement");
  if (std::hypot(sum_sin, sum_cos) < 0.5 * sum_w) return refuse("deputies disagree on the heading");
  fit.heading_rad = std::atan2(sum_sin, sum_cos);
  fit.sigma_rad = 1.0 / std::sqrt(sum_w);
  // Weighted mean of 2 - 2 cos(angle_j - psi) = 1 - |resultant| / sum_w (twice): the RMS chord,
  // equal to the RMS angle for small misfits.
  fit.rms_misfit_rad = std::sqrt(std::max(0.0, 2.0 * (1.0 - std::hypot(sum_sin, sum_cos) / sum_w)));
  fit.deputies_used = n_used;
  fit.ok = true;
  return fit;
}

}  // namespace coopnav::estimator
