// RTKLIB solution files (.pos, what rtkplot and rtkpost users read), written and read by RTKLIB's
// own outsolheads/outsols and readsol: latitude/longitude/height (WGS84, ellipsoidal), GPST as
// yyyy/mm/dd hh:mm:ss.sss, the quality Q and the position covariance as sdn sde sdu sdne sdeu sdun,
// then the velocity and its covariance (vn ve vu sdvn sdve sdvu sdvne sdveu sdvun).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "coopnav/gnss/time.hpp"

namespace coopnav::gnss {

// RTKLIB's solution quality classes (SOLQ_*): the Q column.
enum class SolutionQuality : int {
  none = 0,
  fix = 1,
  floating = 2,
  sbas = 3,
  dgps = 4,
  single = 5,
  ppp = 6,
  dead_reckoning = 7
};

struct Solution {
  GpsTimeNs t_gps_ns = 0;
  Eigen::Vector3d r_e_m = Eigen::Vector3d::Zero();                                         // ECEF position
  Eigen::Vector3d v_e_mps = Eigen::Vector3d::Zero();                                       // ECEF velocity
  Eigen::Matrix3d P_r_e_m2 = Eigen::Matrix3d::Zero(), P_v_e_m2 = Eigen::Matrix3d::Zero();  // ECEF covariances
  SolutionQuality quality = SolutionQuality::single;
  int satellites = 0;
};

// The header lines ("%" comments: program, format legend, column names) that readsol needs
// before the first solution line.
std::string solution_file_header(const std::string& program);
// One solution line; empty for SolutionQuality::none (RTKLIB writes no line for it).
std::string solution_line(const Solution& s);
// Every solution of a .pos file, by RTKLIB's readsol, in time order. Throws std::runtime_error
// when RTKLIB reads nothing from it.
std::vector<Solution> read_solution_file(const std::string& path);

}  // namespace coopnav::gnss
