// Readers shared by the real-data tests of ../shared/data/imu_gnss (ublox_icm_*).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "coopnav/estimator/cooperative_filter.hpp"

namespace coopnav::estimator::testing_data {

inline std::int64_t gps_ns(int gps_week, double tow_s) {
  return static_cast<std::int64_t>(gps_week) * 604'800'000'000'000LL + std::llround(tow_s * 1e9);
}

// imu_*_gpst.csv: tow_s, accel xyz (m/s^2), gyro xyz (rad/s) in the sensor frame; C_bs
// rotates them into the body frame, time_offset_s is the README's imu_t_off.
inline std::vector<ImuSample> read_imu_csv(const std::string& path, const Eigen::Matrix3d& C_bs, int gps_week,
                                           double time_offset_s) {
  std::ifstream in(path);
  std::vector<ImuSample> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'g') continue;
    std::istringstream ss(line);
    double v[7];
    char comma;
    ss >> v[0];
    for (int i = 1; i < 7; ++i) ss >> comma >> v[i];
    if (!ss) continue;
    ImuSample s;
    s.t_gps_ns = gps_ns(gps_week, v[0] + time_offset_s);
    s.specific_force_b_mps2 = C_bs * Eigen::Vector3d(v[1], v[2], v[3]);
    s.angular_rate_b_radps = C_bs * Eigen::Vector3d(v[4], v[5], v[6]);
    out.push_back(s);
  }
  return out;
}

}  // namespace coopnav::estimator::testing_data
