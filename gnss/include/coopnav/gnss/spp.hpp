// Single point positioning (RTKLIB pntpos): per epoch, and over a RINEX file.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::gnss {

struct SppFix {
  GpsTimeNs t_gps_ns = 0;
  Eigen::Vector3d r_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ecef_mps = Eigen::Vector3d::Zero();  // from Doppler when every satellite has one
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;   // WGS84 ellipsoidal
  Eigen::Matrix3d cov_ecef_m2 = Eigen::Matrix3d::Zero();
  double receiver_clock_bias_m = 0.0;  // GPS receiver clock times c
  int satellites_used = 0;
};

struct SppOptions {
  double elevation_mask_deg = 10.0;  // low satellites add multipath more than geometry
  bool gps = true, galileo = true, glonass = true, beidou = true, qzss = true;
};

// Solves one epoch; nullopt when pntpos finds no solution (too few satellites,
// no ephemeris, bad geometry). Non-finite or absurd observables are ignored.
std::optional<SppFix> solve_spp(const ObservationEpoch& epoch, const NavigationData& nav,
                                const SppOptions& options = {});

struct SppRun {
  std::vector<SppFix> fixes;
  int epochs = 0;         // observation epochs read
  int epochs_failed = 0;  // epochs where pntpos found no solution
};

// Reads obs + nav and solves every epoch. Throws std::runtime_error naming the
// file when one cannot be read.
SppRun solve_spp_rinex(const std::string& obs_path, const std::string& nav_path,
                       const SppOptions& options = {});

}  // namespace coopnav::gnss
