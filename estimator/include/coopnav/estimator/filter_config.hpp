// Configuration of the cooperative filter and its initial uncertainty. Defaults follow the
// paper (Table 1 IMU grade) where it states a value, and docs/estimator.md where it does not.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/imu_grade.hpp"

namespace coopnav::estimator {

struct FilterConfig {
  ImuGradeSi imu = to_si(ImuGradeDatasheet{});
  // Biases are first-order Gauss-Markov processes whose steady-state sigma is the bias stability
  // figure and whose correlation time is given here (the paper does not state one).
  double accel_bias_tau_s = 3600.0;
  double gyro_bias_tau_s = 3600.0;
  // What the bias estimate does between updates. false (default): it holds, for a bias made of a
  // turn-on value (the repeatability figure, a random constant) plus the Gauss-Markov in-run part,
  // as in a datasheet grade like Table 1. true: the whole bias is a zero-mean Gauss-Markov process
  // and its estimate decays with tau, which suits MEMS units without a turn-on figure.
  bool bias_estimates_decay = false;

  // Receiver clock (two-state model): white frequency and random-walk frequency noise PSDs,
  // from Allan coefficients h0 = 2e-19, h-2 = 2e-20 of a TCXO: S_f = c^2 h0 / 2, S_g = 2 pi^2 c^2 h-2.
  double clock_white_frequency_psd_m2ps = 9.0e-3;
  double clock_random_walk_frequency_psd_m2ps3 = 3.55e-2;

  // Camera mounting: C_bc rotates body vectors into the paper's CRF (axis 1 boresight, axis 2
  // right, axis 3 down; identity for a forward camera); r_sc_b_m is the lever arm chief CoM ->
  // camera in body axes (eq. 5).
  Eigen::Matrix3d C_bc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d r_sc_b_m = Eigen::Vector3d::Zero();
  // GNSS antenna phase centre relative to the IMU, body axes.
  Eigen::Vector3d r_antenna_b_m = Eigen::Vector3d::Zero();

  double magnetic_declination_rad = 0.0;  // true heading = magnetic heading + declination

  // Chi-square gate: a measurement of m rows is rejected when its NIS exceeds the quantile of
  // chi2(m) at this probability. gate_enabled = false fuses everything finite.
  double gate_probability = 0.9999;
  bool gate_enabled = true;
  // After this many consecutive gate rejections of one source the next measurement of that
  // source is fused without the gate (the filter has drifted beyond its covariance, e.g. after a
  // long GNSS outage); 0 never bypasses. Counted in SourceCounters::gate_bypassed.
  int gate_bypass_after_rejections = 20;

  // Cooperation switches: off runs the same filter without cooperative measurements;
  // a non-empty allow list restricts fusion to those deputies.
  bool use_cooperative = true;
  std::vector<std::string> deputy_allow_list;
  // Time-correlated cooperative errors. false (default): R of eq. (11) weighs the whole reported
  // covariance as white. true: the part an observation marks as first-order Gauss-Markov
  // (CooperativeObs::*_correlated_*) is multiplied by gauss_markov_variance_factor(tau, dt), dt =
  // cooperative_interval_s, so the filter draws from N correlated samples only the information of
  // the effective number of independent ones (docs/estimator.md).
  bool inflate_correlated_cooperative_errors = false;
  double cooperative_interval_s = 1.0;
  bool use_pseudoranges = true;
  bool use_magnetometer = true;

  // Pseudoranges: elevation mask, and sigma^2 = a^2 + (b / sin el)^2 when an observation gives no
  // sigma of its own; Saastamoinen troposphere with a standard atmosphere when enabled.
  double elevation_mask_rad = core::deg_to_rad(10.0);
  double pseudorange_sigma_zenith_m = 0.6;
  double pseudorange_sigma_elevation_m = 0.6;
  bool apply_troposphere_model = true;
  int max_pseudorange_exclusions = 3;  // satellites that may be dropped per epoch by the gate

  // Delayed measurements: kept state/IMU history, and the tolerance within which a stamp is
  // treated as "now" (measurements within it are applied to the nearest IMU epoch).
  std::int64_t history_horizon_ns = 1'000'000'000;
  std::int64_t stamp_tolerance_ns = 2'500'000;
  // A measurement stamped after the latest IMU sample by at most this much is applied after
  // propagating to its stamp with that sample held; later ones are rejected (ahead_of_state).
  std::int64_t max_extrapolation_ns = 20'000'000;
  int history_capacity = 1024;         // IMU epochs kept (at most history_horizon_ns of them)
  int measurement_log_capacity = 512;  // fused measurements kept for re-application

  // IMU input limits: a larger interval is an IMU gap (propagated in sub-steps, counted);
  // larger than max_imu_interval_ns is rejected.
  std::int64_t max_imu_gap_ns = 50'000'000;
  std::int64_t max_imu_interval_ns = 5'000'000'000;
  double max_specific_force_mps2 = 300.0;
  double max_angular_rate_radps = 40.0;
};

// Variance factor (1 + a) / (1 - a), a = exp(-dt / tau): the variance of the mean of N samples of
// a first-order Gauss-Markov error, taken dt apart, over that of N independent ones (large N).
// 1 for tau <= 0 or dt <= 0 (white).
double gauss_markov_variance_factor(double tau_s, double dt_s);

// 1-sigma initial uncertainty of the error state.
struct InitialSigmas {
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Constant(5.0);
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Constant(0.5);
  Eigen::Vector3d attitude_rad = Eigen::Vector3d(0.02, 0.02, 0.1);  // rho north, east, down
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Constant(4.9e-2);
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Constant(1.26e-3);
  double clock_bias_m = 100.0;
  double clock_drift_mps = 10.0;

  // Bias sigmas from the grade's repeatability figures, the rest as given.
  static InitialSigmas from_grade(const ImuGradeSi& grade);
};

}  // namespace coopnav::estimator
