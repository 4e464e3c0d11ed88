// Truth of one vehicle at one instant: what every simulated sensor is drawn from.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace coopnav::sim {

struct TruthState {
  double t_s = 0.0;                                     // seconds since scenario start
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;  // WGS84
  Eigen::Vector3d r_ned_m = Eigen::Vector3d::Zero();    // offset from the scenario origin (local NED)
  Eigen::Vector3d v_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ned_mps2 = Eigen::Vector3d::Zero();             // d(v_ned)/dt
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();         // C_b^n
  Eigen::Vector3d euler_321_rad = Eigen::Vector3d::Zero();          // heading, pitch, roll
  Eigen::Vector3d omega_nb_b_radps = Eigen::Vector3d::Zero();       // body rate relative to NED
  Eigen::Vector3d omega_ib_b_radps = Eigen::Vector3d::Zero();       // what a perfect gyro measures
  Eigen::Vector3d specific_force_b_mps2 = Eigen::Vector3d::Zero();  // what a perfect accelerometer measures
};

}  // namespace coopnav::sim
