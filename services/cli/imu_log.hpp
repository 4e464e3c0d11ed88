// A recorded IMU log, read for replay onto the bus (coopnav sensors --source imu-csv:FILE).
//
// Layout, one sample per line (the *_gpst.csv files of ../shared/data/imu_gnss):
//   gpst_tow_s, ax_mps2, ay_mps2, az_mps2, gx_radps, gy_radps, gz_radps[, counter]
// in the sensor frame, GPS time of week. Lines starting with '#' are comments; one of them may
// give the week as "GPS week N". A first non-comment line that does not start with a number is
// the column header. Every other line that does not parse, holds a NaN/Inf, or goes back in
// time (or repeats a stamp) is counted by reason and skipped.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace coopnav::cli {

struct ImuLogOptions {
  int gps_week = 0;                                    // 0: from the file's "GPS week N" comment
  Eigen::Matrix3d C_bs = Eigen::Matrix3d::Identity();  // sensor -> body: f_b = C_bs f_s
  double time_offset_s = 0.0;                          // added to every stamp (IMU clock offset)
};

struct ImuLogSample {
  std::int64_t t_gps_ns = 0;
  Eigen::Vector3d specific_force_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_b_radps = Eigen::Vector3d::Zero();
  std::uint64_t sensor_counter = 0;  // the log's counter column, else the line number
};

struct ImuLogCounters {
  std::uint64_t lines = 0;       // every line of the file
  std::uint64_t samples = 0;     // accepted
  std::uint64_t malformed = 0;   // wrong field count or not a number
  std::uint64_t non_finite = 0;  // NaN or Inf in a field
  std::uint64_t backwards = 0;   // stamp not after the previous sample's
  std::uint64_t rejected() const { return malformed + non_finite + backwards; }
};

struct ImuLog {
  std::vector<ImuLogSample> samples;
  ImuLogCounters counters;
  int gps_week = 0;
  std::string first_rejection;  // "line N: reason", for the log (empty when none)
};

// Throws std::runtime_error when the file cannot be read or no GPS week is known.
ImuLog read_imu_log(const std::string& path, const ImuLogOptions& options);

// C_bs from the sensor's mounting as roll, pitch, yaw (deg) in the convention of Groves'
// Euler_to_CTM: f_b = C_bs f_s, C_bs the transpose of the 3-2-1 rotation (yaw, pitch, roll).
Eigen::Matrix3d sensor_to_body_from_rpy_deg(double roll_deg, double pitch_deg, double yaw_deg);

}  // namespace coopnav::cli
