// Initial alignment: levelling from the mean specific force of a static (or unaccelerated)
// period, heading from the magnetometer (or any other heading source), gyro bias from the
// residual of the mean angular rate against the Earth rate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>

#include "coopnav/estimator/imu_sample.hpp"

namespace coopnav::estimator {

struct Levelling {
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

// Pitch and roll of a body whose accelerometers read mean_specific_force_b (f = C_n^b (-g)).
// nullopt when the force is not finite or far from 1 g (the vehicle was not static).
std::optional<Levelling> level_from_specific_force(const Eigen::Vector3d& mean_specific_force_b_mps2);

struct StaticAlignment {
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();
  Eigen::Vector3d gyro_bias_b_radps = Eigen::Vector3d::Zero();  // mean rate minus Earth rate
  Eigen::Vector3d mean_specific_force_b_mps2 = Eigen::Vector3d::Zero();
  int samples = 0;
};

// Levels over the samples and applies the given true heading.
std::optional<StaticAlignment> align_static(std::span<const ImuSample> samples, double lat_rad,
                                            double true_heading_rad);

}  // namespace coopnav::estimator
