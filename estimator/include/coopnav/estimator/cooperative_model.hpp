// The cooperative CDGNSS/vision measurement of one deputy, eqs. (4)-(11) of the paper:
// azimuth/elevation (eq. 9, coopnav/core/line_of_sight.hpp) of the camera LOS minus those of the
// CDGNSS-predicted LOS C_b^c C_n^b u_sd^n - C_b^c r_sc^b / |r_sd^n|, with H_j,rho and R_j of eq. (11); R_j
// uses the full 3x3 CDGNSS covariance and the camera's 2x2 az/el covariance.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/measurement.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

struct CooperativeObs {
  std::string deputy_id;
  std::int64_t t_gps_ns = 0;
  double az_rad = 0.0, el_rad = 0.0;  // camera LOS, eq. (9), paper CRF
  Eigen::Matrix2d cov_azel_rad2 = Eigen::Matrix2d::Zero();
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();  // CDGNSS baseline chief -> deputy
  Eigen::Matrix3d cov_r_sd_ned_m2 = Eigen::Matrix3d::Zero();
  // Parts of the two covariances above that are first-order Gauss-Markov with these correlation
  // times (zero: all white); used only with FilterConfig::inflate_correlated_cooperative_errors.
  Eigen::Matrix2d cov_azel_correlated_rad2 = Eigen::Matrix2d::Zero();
  double camera_correlation_time_s = 0.0;
  Eigen::Matrix3d cov_r_sd_correlated_ned_m2 = Eigen::Matrix3d::Zero();
  double cdgnss_correlation_time_s = 0.0;
};

struct CooperativeMeasurement {
  LinearizedMeasurement<2> m;
  Eigen::Vector3d u_predicted_c = Eigen::Vector3d::Zero();  // argument of xi(.)|CDGNSS in eq. (11)
  Eigen::Vector2d azel_predicted_rad = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 3> H_rho = Eigen::Matrix<double, 2, 3>::Zero();  // eq. (11)
  bool valid = false;  // false for a zero baseline or a LOS with no defined azimuth
};

CooperativeMeasurement linearize_cooperative(const NavState& x, const CooperativeObs& obs,
                                             const FilterConfig& config);

}  // namespace coopnav::estimator
