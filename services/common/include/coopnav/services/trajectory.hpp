// Trajectory files that other tools read, one writer for the estimator service (--trajectory)
// and the batch simulator:
//   csv: coopnav's columns (t_gps_ns, mode, lat/lon/height, v_ned, heading/pitch/roll, sigmas);
//   tum: "t tx ty tz qx qy qz qw" for evo (TUM RGB-D format): t in GPS seconds, the position in the
//        NED frame tangent at an origin written on the first line ("# ... origin_lat_deg=..."),
//        q the body (forward-right-down) to that frame, Hamilton, scalar last;
//   pos: RTKLIB's solution file (rtkplot, rtkpost users), written by RTKLIB (gnss/solution_file.hpp).
// Files are appended to, never truncated (OutputFile): a restart continues the file, a TUM file
// keeps the origin its first line names.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "coopnav/core/frames.hpp"
#include "coopnav/services/output_file.hpp"

namespace coopnav::v1 {
class NavState;
}

namespace coopnav::services {

enum class TrajectoryFormat { csv, tum, pos };
enum class TrajectoryMode { aligning, navigating, degraded, failed };

// "csv", "tum", "pos"; "auto" (or empty) picks by the path's extension (.tum, .pos; else csv).
// Throws std::invalid_argument for another name.
TrajectoryFormat trajectory_format(std::string_view name, const std::string& path);
const char* to_string(TrajectoryFormat f);

struct TrajectorySample {
  std::int64_t t_gps_ns = 0;
  TrajectoryMode mode = TrajectoryMode::navigating;
  core::Geodetic position;
  Eigen::Vector3d v_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  // C_b^n
  Eigen::Matrix3d P_r_ned_m2 = Eigen::Matrix3d::Zero();      // position error covariance, NED
  Eigen::Matrix3d P_v_ned_m2 = Eigen::Matrix3d::Zero();      // velocity error covariance, NED
  double heading_sigma_rad = 0.0;
};

// The position and velocity covariance in NED from the filter's error-state block over
// dlat dlon dh (rad, rad, m, h up) and dv_ned (m/s), at latitude `lat_rad` and height `h_m`.
void set_covariance_from_error_state(TrajectorySample& s, const Eigen::Matrix<double, 6, 6>& P_pos_vel);
// From a nav/state message (its full covariance in error_state_labels order).
TrajectorySample trajectory_sample(const v1::NavState& m);

struct TrajectoryOptions {
  TrajectoryFormat format = TrajectoryFormat::csv;
  OutputFileOptions file;
  std::optional<core::Geodetic> tum_origin;  // default: the existing file's, else the first sample
  std::string program = "coopnav";           // named in the .pos header
};

class TrajectoryWriter {
 public:
  // Throws std::runtime_error when the file cannot be opened, or when a TUM file to append to
  // names no origin (a file coopnav did not write).
  TrajectoryWriter(const std::string& path, TrajectoryOptions options);
  void write(const TrajectorySample& s);
  void poll() { file_.poll(); }
  void flush() { file_.flush(); }
  const OutputFile& file() const { return file_; }
  OutputFile& file() { return file_; }
  TrajectoryFormat format() const { return options_.format; }
  const std::optional<core::Geodetic>& tum_origin() const { return options_.tum_origin; }

 private:
  std::string line(const TrajectorySample& s);
  TrajectoryOptions options_;
  OutputFile file_;
  bool header_due_ = false;
};

// The origin a TUM file's first line names, if it does.
std::optional<core::Geodetic> tum_origin_of(std::string_view first_line);

}  // namespace coopnav::services
