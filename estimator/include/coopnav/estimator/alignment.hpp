// Initial alignment: levelling from the mean specific force of a static (or unaccelerated)
// period, heading from the magnetometer (or any other heading source), gyro bias from the
// residual of the mean angular rate against the Earth rate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string_view>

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
  std::string_view reason;  // why it was refused (empty when ok)
  double heading_rad = 0.0;        // true heading, (-pi, pi]
  double sigma_rad = 0.0;          // 1 / sqrt(sum of the weights): first-order sigma of the fit
  double rms_misfit_rad = 0.0;     // weighted RMS of the per-deputy angles about the fit (chord)
  int deputies_used = 0;
};

HeadingFit heading_from_cooperative(std::span<const CooperativeHeadingObs> obs, const Levelling& level,
                                    const Eigen::Matrix3d& C_bc, const Eigen::Vector3d& r_sc_b_m,
                                    const HeadingFitOptions& options = {});

}  // namespace coopnav::estimator
