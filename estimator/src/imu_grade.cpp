#include "coopnav/estimator/imu_grade.hpp"

#include <cmath>

#include "coopnav/core/units.hpp"

namespace coopnav::estimator {

ImuGradeSi to_si(const ImuGradeDatasheet& d) {
  constexpr double kSqrtHour_s = 60.0;  // sqrt(3600 s)
  ImuGradeSi s;
  s.velocity_random_walk_mps_per_sqrt_s = d.velocity_random_walk_mps_per_sqrt_h / kSqrtHour_s;
  s.accel_bias_stability_mps2 = d.accel_bias_stability_mg * 1e-3 * kStandardGravity_mps2;
  s.accel_bias_repeatability_mps2 = d.accel_bias_repeatability_mg * 1e-3 * kStandardGravity_mps2;
  s.angular_random_walk_rad_per_sqrt_s = d.angular_random_walk_deg_per_sqrt_h * core::kDeg_rad / kSqrtHour_s;
  s.gyro_bias_stability_radps = d.gyro_bias_stability_deg_per_h * core::kDeg_rad / 3600.0;
  s.gyro_bias_repeatability_radps = d.gyro_bias_repeatability_deg_per_h * core::kDeg_rad / 3600.0;
  return s;
}

}  // namespace coopnav::estimator
