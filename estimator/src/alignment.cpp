#include "coopnav/estimator/alignment.hpp"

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

}  // namespace coopnav::estimator
