// Simulated sensor streams of the chief, drawn from truth with seeded noise:
// IMU (Table 1 grade by default), biased magnetometer heading, GNSS pseudoranges
// from broadcast orbits, and the cooperative measurement of each deputy at
// measurement level (CDGNSS baseline and camera az/el, eqs. 9-11 inputs).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/sim/scenario.hpp"

namespace coopnav::gnss {
class NavigationData;
}

namespace coopnav::sim {

struct ImuMeasurement {
  double t_s = 0.0;
  Eigen::Vector3d specific_force_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_b_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d true_accel_bias_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d true_gyro_bias_b_radps = Eigen::Vector3d::Zero();
};

struct HeadingMeasurement {
  double t_s = 0.0;
  double heading_rad = 0.0;
};

struct Pseudorange {
  int prn = 0;                                             // GPS PRN
  Eigen::Vector3d r_sat_ecef_m = Eigen::Vector3d::Zero();  // at transmission, not Earth-rotated
  double sat_clock_bias_m = 0.0;                           // satellite clock offset times c
  double pseudorange_m = 0.0;
  double elevation_rad = 0.0;
};

struct PseudorangeEpoch {
  double t_s = 0.0;
  std::vector<Pseudorange> satellites;
};

struct CooperativeMeasurement {
  double t_s = 0.0;            // measurement time (both CDGNSS and camera, synchronised)
  double delivered_t_s = 0.0;  // when the chief receives it (t_s + latency)
  std::string deputy_id;
  double az_rad = 0.0, el_rad = 0.0;  // camera LOS, eq. (9), paper CRF
  Eigen::Matrix2d cov_azel_rad2 = Eigen::Matrix2d::Identity();
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();  // CDGNSS baseline chief -> deputy
  Eigen::Matrix3d cov_r_sd_ned_m2 = Eigen::Matrix3d::Identity();
  // Gauss-Markov parts of the two covariances above and their correlation times (zero: white).
  Eigen::Matrix2d cov_azel_correlated_rad2 = Eigen::Matrix2d::Zero();
  double camera_correlation_time_s = 0.0;
  Eigen::Matrix3d cov_r_sd_correlated_ned_m2 = Eigen::Matrix3d::Zero();
  double cdgnss_correlation_time_s = 0.0;
  Eigen::Vector3d true_r_sd_ned_m = Eigen::Vector3d::Zero();
};

struct SensorStreams {
  std::vector<ImuMeasurement> imu;
  std::vector<HeadingMeasurement> heading;
  std::vector<PseudorangeEpoch> gnss;
  std::vector<CooperativeMeasurement> cooperative;  // sorted by delivered_t_s
  double true_receiver_clock_bias_m0 = 0.0;
  // Boresight calibration error of this run (small rotation vector about the camera axes) and the
  // true body -> CRF rotation it gives; the filter uses the nominal camera_C_bc().
  Eigen::Vector3d true_camera_misalignment_c_rad = Eigen::Vector3d::Zero();
  Eigen::Matrix3d true_C_bc = Eigen::Matrix3d::Identity();
};

// Camera orientation C_b^c (body -> paper CRF) from the scenario's camera angles.
Eigen::Matrix3d camera_C_bc(const CooperativeSetup& c);

// The true C_b^c of a camera whose frame is the nominal C_bc rotated by the small rotation
// vector e_c (camera axes): C_b^c_true = C(e_c)^T C_bc, about (I - [e_c x]) C_bc.
Eigen::Matrix3d misaligned_C_bc(const Eigen::Matrix3d& C_bc, const Eigen::Vector3d& e_c_rad);

// Generates every stream of the chief for one Monte Carlo run. `nav` gives the
// satellite orbits; the same seed always gives the same streams.
SensorStreams simulate_chief_sensors(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed);

}  // namespace coopnav::sim
