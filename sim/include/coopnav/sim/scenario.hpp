// A scenario: vehicles and their trajectories, sensors, GNSS setup, duration and
// seed, read from a YAML file (sim/scenarios/). Every assumption the paper leaves
// open is a field here, so results can be compared.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/estimator/imu_grade.hpp"
#include "coopnav/sim/trajectory.hpp"

namespace coopnav::sim {

enum class Role { chief, deputy };

struct VehicleSpec {
  std::string id;
  Role role = Role::deputy;
  std::shared_ptr<const Path> path;
  // A deputy's cooperative window [join_s, leave_s): outside it the chief gets neither its
  // baseline nor its line of sight (it flies its path all the same). Default: the whole run.
  double join_s = 0.0;
  double leave_s = std::numeric_limits<double>::infinity();
  bool present_at(double t_s) const;
};

struct ImuSetup {
  estimator::ImuGradeDatasheet grade;  // Table 1 by default
  double rate_hz = 200.0;
  double bias_correlation_time_s = 600.0;  // first-order Gauss-Markov in-run bias
};

struct MagnetometerSetup {
  double rate_hz = 10.0;
  double heading_bias_deg = 2.0;  // unknown to the filter (the paper's premise)
  double sigma_deg = 0.5;         // white noise of the heading measurement
  double filter_sigma_deg = 1.0;  // what the filter assumes
};

struct GnssSetup {
  std::string nav_file;  // RINEX nav; "rtklib:NAME": RTKLIB's test data (data_dir.hpp)
  double rate_hz = 1.0;
  double pseudorange_sigma_m = 2.0;
  double elevation_mask_deg = 10.0;
  double receiver_clock_drift_mps = 0.5;  // receiver clock drift times c
};

struct CooperativeSetup {
  double rate_hz = 5.0;
  Eigen::Vector3d cdgnss_sigma_ned_m{0.01, 0.01, 0.02};  // white part of the baseline error
  // Time-correlated part (multipath, residual atmosphere): first-order Gauss-Markov per axis.
  Eigen::Vector3d cdgnss_correlated_sigma_ned_m{0.0, 0.0, 0.0};
  double cdgnss_correlation_time_s = 60.0;
  // Each baseline's error is the deputy antenna's error minus the chief antenna's (moving base:
  // every baseline of an epoch shares the chief's multipath and noise). This is the fraction of
  // each baseline's error variance (white and correlated alike) owned by the chief antenna, so
  // common to all baselines; 0 draws the baselines independently.
  double cdgnss_chief_variance_share = 0.0;
  double camera_sigma_deg = 0.030;  // IFOV of the paper's chief camera (white part)
  // Time-correlated part of the LOS error (centroid bias as the target's aspect changes,
  // residual calibration): first-order Gauss-Markov on az and el.
  double camera_correlated_sigma_deg = 0.0;
  double camera_correlation_time_s = 60.0;
  Eigen::Vector3d r_sc_b_m{0.10, 0.0, 0.05};            // camera lever arm in body
  Eigen::Vector3d camera_euler_321_deg{0.0, 0.0, 0.0};  // C_b^c as heading/pitch/roll of the camera
  // Boresight calibration error: the true camera frame is the nominal C_b^c rotated by small
  // angles about the camera axes, drawn once per run with this sigma per axis. The filter, like
  // eq. (6), uses the nominal C_b^c, so the error is constant and unknown to it.
  double camera_misalignment_sigma_deg = 0.0;
  double latency_s = 0.0;  // measurements delivered this late
};

// Options of the estimator that a scenario may change (defaults: the library's).
struct FilterOptions {
  // Weigh the Gauss-Markov part of the cooperative errors by its effective number of independent
  // samples (estimator::FilterConfig::inflate_correlated_cooperative_errors).
  bool inflate_correlated_cooperative_errors = false;
};

// Paper values for this case, when it has them (Table 2 or the text).
struct PaperReference {
  std::optional<Eigen::Vector3d> acc_bias_rms_mps2, acc_bias_max_mps2;
  std::optional<Eigen::Vector3d> gyro_bias_rms_radps, gyro_bias_max_radps;
  std::optional<Eigen::Vector3d> att_rms_deg, att_max_deg;
  std::string figures;  // e.g. "Figs. 5-6"
};

struct Scenario {
  std::string name, description, source_file;
  std::vector<std::string> assumptions;
  GeodeticOrigin origin;
  int gps_week = 1590;
  double start_tow_s = 381600.0;
  double duration_s = 300.0;
  double rms_from_s = 60.0;
  std::uint64_t seed = 1;
  ImuSetup imu;
  MagnetometerSetup magnetometer;
  GnssSetup gnss;
  CooperativeSetup cooperative;
  FilterOptions filter;
  std::vector<VehicleSpec> vehicles;
  PaperReference reference;

  const VehicleSpec& chief() const;
  std::vector<const VehicleSpec*> deputies() const;
};

// Reads a scenario. Throws std::runtime_error "FILE: FIELD: what was expected".
Scenario load_scenario(const std::string& path);

}  // namespace coopnav::sim
