#include "coopnav/estimator/alignment.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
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
  a.gyro_bias_b_radps = w - a.q_nb.conjugate() * core::earth::earth_rate_ned_radps(lat_rad);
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
  if (!std::isfinite(level.pitch_rad) || !std::isfinite(level.roll_rad) || !C_bc.allFinite() ||
      !r_sc_b_m.allFinite())
    return refuse("non-finite levelling or camera mounting");
  // C_level = R_y(pitch) R_x(roll): body to the heading-free level frame (C_b^n at heading 0).
  const Eigen::Matrix3d C_level =
      q_nb_from_euler_321(0.0, level.pitch_rad, level.roll_rad).toRotationMatrix();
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
    const Eigen::Vector3d u_c(std::cos(o.el_rad) * std::cos(o.az_rad),
                              std::cos(o.el_rad) * std::sin(o.az_rad), -std::sin(o.el_rad));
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
    const double sigma2 = (o.sigma_los_rad * o.sigma_los_rad +
                           o.sigma_baseline_m * o.sigma_baseline_m / (range_sd_m * range_sd_m)) /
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

namespace coopnav::estimator {

StaticWindow assess_static_window(std::span<const ImuSample> samples, const StaticWindowLimits& limits) {
  StaticWindow w;
  auto refuse = [&w](std::string_view why) {
    w.ok = false;
    w.reason = why;
    return w;
  };
  Eigen::Vector3d f_sum = Eigen::Vector3d::Zero(), w_sum = Eigen::Vector3d::Zero();
  for (const ImuSample& s : samples) {
    if (!s.specific_force_b_mps2.allFinite() || !s.angular_rate_b_radps.allFinite()) {
      ++w.non_finite;
      continue;
    }
    f_sum += s.specific_force_b_mps2;
    w_sum += s.angular_rate_b_radps;
    ++w.samples;
  }
  if (w.samples < std::max(1, limits.min_samples)) return refuse("too few finite IMU samples in the window");
  w.mean_specific_force_b_mps2 = f_sum / w.samples;
  w.mean_angular_rate_b_radps = w_sum / w.samples;
  const Eigen::Vector3d u = w.mean_specific_force_b_mps2.normalized();
  double sq = 0.0, sq_tilt = 0.0;
  for (const ImuSample& s : samples) {
    if (!s.specific_force_b_mps2.allFinite() || !s.angular_rate_b_radps.allFinite()) continue;
    const Eigen::Vector3d d = s.specific_force_b_mps2 - w.mean_specific_force_b_mps2;
    sq += d.squaredNorm();
    sq_tilt += (d - d.dot(u) * u).squaredNorm();
  }
  w.force_error_mps2 = w.mean_specific_force_b_mps2.norm() - limits.gravity_mps2;
  w.force_spread_mps2 = std::sqrt(sq / w.samples);
  w.tilt_spread_mps2 = std::sqrt(sq_tilt / w.samples);
  if (!(std::abs(w.force_error_mps2) <= limits.max_force_error_mps2))
    return refuse("mean specific-force norm far from g (accelerating)");
  if (!(w.force_spread_mps2 <= limits.max_force_spread_mps2))
    return refuse("specific force spreads beyond the limit (manoeuvring or shaking)");
  if (!(w.mean_angular_rate_b_radps.norm() <= limits.max_mean_rate_radps))
    return refuse("mean angular rate above the limit (turning)");
  if (!level_from_specific_force(w.mean_specific_force_b_mps2))
    return refuse("no levelling from the mean specific force");
  w.ok = true;
  return w;
}

double levelling_sigma_rad(const StaticWindow& window, double accel_bias_sigma_mps2,
                           double accel_noise_sigma_mps2, double gravity_mps2) {
  const double n = std::max(1, window.samples);
  const double noise_sq = accel_noise_sigma_mps2 * accel_noise_sigma_mps2;
  // Across f the white noise has two axes; what the spread holds beyond it is real tilt change.
  const double tilt_change_sq =
      std::max(0.0, window.tilt_spread_mps2 * window.tilt_spread_mps2 - 2.0 * noise_sq);
  const double sum_sq = accel_bias_sigma_mps2 * accel_bias_sigma_mps2 + noise_sq / n + tilt_change_sq;
  return std::sqrt(sum_sq) / gravity_mps2;
}

namespace {

bool valid_options(const MagneticHeadingOptions& o) {
  return std::isfinite(o.declination_rad) && std::isfinite(o.bias_sigma_rad) && o.bias_sigma_rad >= 0.0 &&
         std::isfinite(o.tilt_sigma_rad) && o.tilt_sigma_rad >= 0.0 && std::isfinite(o.max_spread_rad);
}

// Circular mean and RMS chord of angles given as (sin, cos) sums over n.
struct CircularMean {
  double mean_rad = 0.0, spread_rad = 0.0;
};
CircularMean circular_mean(double sum_sin, double sum_cos, int n) {
  const double r = std::hypot(sum_sin, sum_cos) / n;
  return {std::atan2(sum_sin, sum_cos), std::sqrt(std::max(0.0, 2.0 * (1.0 - r)))};
}

}  // namespace

MagneticHeading heading_from_magnetometer(std::span<const Eigen::Vector3d> field_b_nt, double field_sigma_nt,
                                          const Levelling& level, const MagneticHeadingOptions& options) {
  MagneticHeading h;
  auto refuse = [&h](std::string_view why) {
    h.ok = false;
    h.reason = why;
    return h;
  };
  if (field_b_nt.empty()) return refuse("no magnetometer samples");
  if (!valid_options(options) || !std::isfinite(field_sigma_nt) || field_sigma_nt < 0.0 ||
      !std::isfinite(level.pitch_rad) || !std::isfinite(level.roll_rad))
    return refuse("non-finite levelling, sigma or options");
  const Eigen::Matrix3d C_level =
      q_nb_from_euler_321(0.0, level.pitch_rad, level.roll_rad).toRotationMatrix();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double sum_sin = 0.0, sum_cos = 0.0;
  for (const Eigen::Vector3d& m : field_b_nt) {
    if (!m.allFinite()) return refuse("non-finite magnetometer sample");
    const Eigen::Vector3d m_l = C_level * m;
    sum += m_l;
    const double horizontal = std::hypot(m_l.x(), m_l.y());
    if (horizontal > 0.0) {
      sum_sin += -m_l.y() / horizontal;  // per-sample magnetic heading, for the spread
      sum_cos += m_l.x() / horizontal;
    }
  }
  const int n = static_cast<int>(field_b_nt.size());
  const Eigen::Vector3d m_l = sum / n;
  const double horizontal_nt = std::hypot(m_l.x(), m_l.y());
  if (!(horizontal_nt >= options.min_horizontal_field_nt))
    return refuse("horizontal field too weak (near a magnetic pole, or no Earth field)");
  h.spread_rad = circular_mean(sum_sin, sum_cos, n).spread_rad;
  if (!(h.spread_rad <= options.max_spread_rad))
    return refuse("magnetometer headings spread beyond the limit (turning or disturbed)");
  const double magnetic_heading_rad = std::atan2(-m_l.y(), m_l.x());
  h.heading_rad = core::wrap_pi(magnetic_heading_rad + options.declination_rad);
  // Noise across the horizontal field turns the heading by sigma / |m_h| per sample; a tilt error
  // about the field's horizontal direction turns it by tan(inclination) times the tilt.
  const double white = field_sigma_nt / (horizontal_nt * std::sqrt(static_cast<double>(n)));
  const double tilt = std::abs(m_l.z()) / horizontal_nt * options.tilt_sigma_rad;
  h.sigma_rad = std::sqrt(white * white + tilt * tilt + options.bias_sigma_rad * options.bias_sigma_rad);
  h.samples = n;
  h.ok = true;
  return h;
}

MagneticHeading heading_from_compass(std::span<const double> magnetic_heading_rad, double sigma_rad,
                                     const MagneticHeadingOptions& options) {
  MagneticHeading h;
  auto refuse = [&h](std::string_view why) {
    h.ok = false;
    h.reason = why;
    return h;
  };
  if (magnetic_heading_rad.empty()) return refuse("no compass headings");
  if (!valid_options(options) || !std::isfinite(sigma_rad) || !(sigma_rad > 0.0))
    return refuse("non-finite or non-positive sigma or options");
  double sum_sin = 0.0, sum_cos = 0.0;
  for (double a : magnetic_heading_rad) {
    if (!std::isfinite(a)) return refuse("non-finite compass heading");
    sum_sin += std::sin(a);
    sum_cos += std::cos(a);
  }
  const int n = static_cast<int>(magnetic_heading_rad.size());
  const CircularMean c = circular_mean(sum_sin, sum_cos, n);
  h.spread_rad = c.spread_rad;
  if (!(h.spread_rad <= options.max_spread_rad))
    return refuse("compass headings spread beyond the limit (turning or disturbed)");
  h.heading_rad = core::wrap_pi(c.mean_rad + options.declination_rad);
  // The white part from the stated sigma, or from the spread when the samples say it is larger.
  const double per_sample = std::max(sigma_rad, h.spread_rad);
  h.sigma_rad = std::sqrt(per_sample * per_sample / n + options.bias_sigma_rad * options.bias_sigma_rad);
  h.samples = n;
  h.ok = true;
  return h;
}

CourseHeading heading_from_course(const Eigen::Vector3d& v_ned_mps, const Eigen::Matrix2d& cov_v_ne_m2ps2,
                                  double min_speed_mps, double misalignment_sigma_rad) {
  CourseHeading h;
  auto refuse = [&h](std::string_view why) {
    h.ok = false;
    h.reason = why;
    return h;
  };
  if (!v_ned_mps.allFinite() || !cov_v_ne_m2ps2.allFinite() || !std::isfinite(min_speed_mps) ||
      !std::isfinite(misalignment_sigma_rad) || misalignment_sigma_rad < 0.0 || min_speed_mps <= 0.0)
    return refuse("non-finite velocity, covariance or options");
  h.speed_mps = v_ned_mps.head<2>().norm();
  if (h.speed_mps < min_speed_mps) return refuse("horizontal speed below the minimum for a course");
  h.heading_rad = std::atan2(v_ned_mps.y(), v_ned_mps.x());
  // Cross-track unit vector: the velocity error along it turns the course by sigma / speed.
  const Eigen::Vector2d across(-v_ned_mps.y() / h.speed_mps, v_ned_mps.x() / h.speed_mps);
  const double cross_var_m2ps2 = std::max(0.0, across.dot(cov_v_ne_m2ps2 * across));
  const double course_var = cross_var_m2ps2 / (h.speed_mps * h.speed_mps);
  h.sigma_rad = std::sqrt(course_var + misalignment_sigma_rad * misalignment_sigma_rad);
  h.ok = true;
  return h;
}

}  // namespace coopnav::estimator
