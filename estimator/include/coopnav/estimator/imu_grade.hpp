// IMU error grade as datasheet figures, and their SI equivalents. The paper's
// Table 1 (Honeywell HG1120 class) is the default. All unit conversions of IMU
// figures happen here.
#pragma once

namespace coopnav::estimator {

struct ImuGradeDatasheet {
  double velocity_random_walk_mps_per_sqrt_h = 0.04;
  double accel_bias_stability_mg = 0.03;
  double accel_bias_repeatability_mg = 5.0;
  double angular_random_walk_deg_per_sqrt_h = 0.3;
  double gyro_bias_stability_deg_per_h = 10.0;
  double gyro_bias_repeatability_deg_per_h = 260.0;
};

struct ImuGradeSi {
  double velocity_random_walk_mps_per_sqrt_s = 0.0;  // accelerometer white noise density
  double accel_bias_stability_mps2 = 0.0;
  double accel_bias_repeatability_mps2 = 0.0;
  double angular_random_walk_rad_per_sqrt_s = 0.0;  // gyro white noise density
  double gyro_bias_stability_radps = 0.0;
  double gyro_bias_repeatability_radps = 0.0;
};

constexpr double kStandardGravity_mps2 = 9.80665;  // 1 g as used by "mg" figures

ImuGradeSi to_si(const ImuGradeDatasheet& d);

}  // namespace coopnav::estimator
