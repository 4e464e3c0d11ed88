// Initial alignment: levelling from the mean specific force of a static (or unaccelerated)
// period (and whether the period was one), heading from the cooperative fit or the
// magnetometer, gyro bias from the residual of the mean angular rate against the Earth rate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string_view>

#include "coopnav/estimator/imu_grade.hpp"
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

// Heading from cooperative measurements after levelling (issue: no magnetometer). Per deputy j the
// camera LOS (az/el in the paper's CRF, eq. 9) gives the direction chief CoM -> deputy in body axes,
//   b_j = r_sc^b + rho_j C_bc^T u_c(az, el),  rho_j = |r_cd| from |b_j| = |r_sd^n| (rotation keeps
// norms; the positive root of rho^2 + 2 rho (r_sc . u) + |r_sc|^2 - |r_sd|^2 = 0, so the lever arm is
// exact without iterating on the heading), and the CDGNSS baseline gives the same vector in NED.
// With pitch/roll known, v_j = C_level b_j must satisfy r_sd^n = R_z(psi) v_j; the heading is the
// weighted circular mean of the horizontal angles from v_j to r_sd^n:
//   psi = atan2(sum w_j (v_h x n_h) / (|v_h| |n_h|), sum w_j (v_h . n_h) / (|v_h| |n_h|)),
// w_j = 1 / sigma_j^2 with sigma_j^2 = (sigma_los^2 + sigma_baseline^2 / |r_sd|^2) / c_j^2 and c_j the
// smaller of the horizontal fractions |v_h| / |v| and |n_h| / |n| (a near-vertical LOS carries no
// heading).
struct CooperativeHeadingObs {
  double az_rad = 0.0, el_rad = 0.0;                     // camera LOS, eq. (9), paper CRF
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();  // CDGNSS baseline chief CoM -> deputy
  double sigma_los_rad = 1e-3;                           // camera angular sigma
  double sigma_baseline_m = 0.02;                        // CDGNSS baseline sigma per axis
};

struct HeadingFitOptions {
  // A deputy whose LOS is within asin(min_horizontal_fraction) of the vertical is not used.
  double min_horizontal_fraction = 0.17;  // about 10 deg from the vertical
  double min_baseline_m = 1.0;
};

struct HeadingFit {
  bool ok = false;
  std::string_view reason;      // why it was refused (empty when ok)
  double heading_rad = 0.0;     // true heading, (-pi, pi]
  double sigma_rad = 0.0;       // 1 / sqrt(sum of the weights): first-order sigma of the fit
  double rms_misfit_rad = 0.0;  // weighted RMS of the per-deputy angles about the fit (chord)
  int deputies_used = 0;
};

HeadingFit heading_from_cooperative(std::span<const CooperativeHeadingObs> obs, const Levelling& level,
                                    const Eigen::Matrix3d& C_bc, const Eigen::Vector3d& r_sc_b_m,
                                    const HeadingFitOptions& options = {});

// Whether a window of IMU samples is quasi-static (or unaccelerated) enough to level from its
// mean specific force, and how well it levels. Static or in unaccelerated flight f = C_n^b (-g):
// its norm is g and it does not change. The window is refused when the mean norm is far from g
// (accelerating), when the samples spread about their mean more than the limit (manoeuvring or
// shaking), or when the mean angular rate is large (turning: a centripetal acceleration).
struct StaticWindowLimits {
  double gravity_mps2 = kStandardGravity_mps2;  // local normal gravity (earth::gravity_ned_mps2)
  double max_force_error_mps2 = 0.3;            // | |mean f| - g |
  double max_force_spread_mps2 = 0.3;           // RMS of |f_i - mean f|
  double max_mean_rate_radps = 0.035;           // |mean angular rate|, about 2 deg/s
  int min_samples = 10;
};

struct StaticWindow {
  bool ok = false;
  std::string_view reason;  // why it was refused (empty when ok)
  Eigen::Vector3d mean_specific_force_b_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_angular_rate_b_radps = Eigen::Vector3d::Zero();
  double force_error_mps2 = 0.0;   // |mean f| - g
  double force_spread_mps2 = 0.0;  // RMS of |f_i - mean f|
  double tilt_spread_mps2 = 0.0;   // RMS of the part of f_i - mean f across mean f (tilt changes)
  int samples = 0;
  int non_finite = 0;  // samples left out
};

StaticWindow assess_static_window(std::span<const ImuSample> samples, const StaticWindowLimits& limits = {});

// 1-sigma pitch/roll error of levelling from a window that assess_static_window accepted:
// accelerometer bias over g, the white noise of the mean (accel_noise_sigma_mps2 per sample),
// and the tilt the vehicle went through in the window (the across-f spread in excess of the
// noise): the mean is the window's mean attitude, not the attitude at any one instant in it.
double levelling_sigma_rad(const StaticWindow& window, double accel_bias_sigma_mps2,
                           double accel_noise_sigma_mps2, double gravity_mps2 = kStandardGravity_mps2);

// Heading from the magnetometer after levelling. The filter's magnetometer model (eq. 3,
// magnetometer_model.hpp) knows the field only through the declination (true = magnetic +
// declination): the reference direction is magnetic north, and the field's horizontal part in the
// heading-free level frame, m_l = C_level m_b, gives the magnetic heading atan2(-m_l,e, m_l,n).
// The magnetometer's own bias (hard and soft iron) is not in the samples' noise: it enters as a
// floor bias_sigma_rad; the levelling error adds tan(inclination) times the tilt sigma.
struct MagneticHeadingOptions {
  double declination_rad = 0.0;             // FilterConfig::magnetic_declination_rad
  double bias_sigma_rad = 0.0524;           // magnetometer heading bias, 1 sigma (3 deg)
  double tilt_sigma_rad = 0.0;              // levelling_sigma_rad of the window
  double min_horizontal_field_nt = 1000.0;  // Earth's is 20000-40000 nT away from the poles
  double max_spread_rad = 0.175;            // compass headings spread beyond 10 deg: turning or disturbed
};

struct MagneticHeading {
  bool ok = false;
  std::string_view reason;   // why it was refused (empty when ok)
  double heading_rad = 0.0;  // true heading, (-pi, pi]
  double sigma_rad = 0.0;
  double spread_rad = 0.0;  // RMS chord of the samples about their mean (compass) or 0
  int samples = 0;
};

// From field vectors (body axes, nT; field_sigma_nt the white noise per axis and sample).
MagneticHeading heading_from_magnetometer(std::span<const Eigen::Vector3d> field_b_nt, double field_sigma_nt,
                                          const Levelling& level, const MagneticHeadingOptions& options = {});
// From a compass module's magnetic headings (sigma_rad per sample): circular mean plus declination.
MagneticHeading heading_from_compass(std::span<const double> magnetic_heading_rad, double sigma_rad,
                                     const MagneticHeadingOptions& options = {});

// Heading from the course over ground, for a vehicle that moves where it points (car, walker,
// fixed wing; not a multirotor, which flies any way it faces): atan2(v_e, v_n). Its sigma: the
// velocity's cross-track sigma over the speed, plus misalignment_sigma_rad for the angle between
// where the body points and where it goes (crabbing, side-slip, a hand-held device's yaw).
struct CourseHeading {
  bool ok = false;
  std::string_view reason;   // why it was refused (empty when ok)
  double heading_rad = 0.0;  // (-pi, pi]
  double sigma_rad = 0.0;
  double speed_mps = 0.0;  // horizontal
};

CourseHeading heading_from_course(const Eigen::Vector3d& v_ned_mps, const Eigen::Matrix2d& cov_v_ne_m2ps2,
                                  double min_speed_mps, double misalignment_sigma_rad);

}  // namespace coopnav::estimator
