#include "coopnav/estimator/cooperative_model.hpp"

#include <cmath>

#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/rotation.hpp"
#include "coopnav/core/units.hpp"

namespace coopnav::estimator {

CooperativeMeasurement linearize_cooperative(const NavState& x, const CooperativeObs& obs,
                                             const FilterConfig& config) {
  CooperativeMeasurement out;
  const double range = obs.r_sd_ned_m.norm();
  if (!(range > 1e-3)) return out;
  const Eigen::Vector3d u_sd_n = obs.r_sd_ned_m / range;
  const Eigen::Matrix3d C_bn = x.q_nb.toRotationMatrix().transpose();  // NED -> body
  const Eigen::Matrix3d C_cn = config.C_bc * C_bn;                     // C_b^c C_n^b
  // Eq. (5): u_c = C_b^c C_n^b u_sd^n - C_b^c r_sc^b / |r_sd^n|.
  const Eigen::Vector3d lever_c = config.C_bc * config.r_sc_b_m;
  const Eigen::Vector3d u_c = C_cn * u_sd_n - lever_c / range;
  if (u_c.x() * u_c.x() + u_c.y() * u_c.y() < 1e-12 * u_c.squaredNorm()) return out;  // Az undefined
  const Eigen::Matrix<double, 2, 3> dxi_du = core::azimuth_elevation_jacobian(u_c);   // eq. (9)

  out.u_predicted_c = u_c;
  out.azel_predicted_rad = core::azimuth_elevation_rad(u_c);
  // Eq. (11): residual = xi(camera) - xi(CDGNSS prediction), azimuth wrapped.
  out.m.residual(0) = core::wrap_pi(obs.az_rad - out.azel_predicted_rad(0));
  out.m.residual(1) = obs.el_rad - out.azel_predicted_rad(1);
  // Eq. (11): H_j,rho = d xi / d u  C_b^c C_n^b [u_sd^n x].
  out.H_rho = dxi_du * C_cn * core::skew(u_sd_n);
  out.m.H.setZero();
  out.m.H.block<2, 3>(0, error_index::kAttitude) = out.H_rho;
  // Eq. (11): R_j = J Sigma_CDGNSS J^T + camera term, J = d xi/du (C_b^c C_n^b du_sd/dr_sd + the
  // lever-arm term's dependence on |r_sd|), with the full 3x3 CDGNSS covariance.
  const Eigen::Matrix3d du_dr = (Eigen::Matrix3d::Identity() - u_sd_n * u_sd_n.transpose()) / range;
  const Eigen::Matrix<double, 2, 3> J_r =
      dxi_du * (C_cn * du_dr + lever_c * u_sd_n.transpose() / (range * range));
  Eigen::Matrix3d cov_r = obs.cov_r_sd_ned_m2;
  Eigen::Matrix2d cov_azel = obs.cov_azel_rad2;
  if (config.inflate_correlated_cooperative_errors) {  // correlated part weighed by its effective samples
    const double dt_s = config.cooperative_interval_s;
    cov_r += (gauss_markov_variance_factor(obs.cdgnss_correlation_time_s, dt_s) - 1.0) *
             obs.cov_r_sd_correlated_ned_m2;
    cov_azel += (gauss_markov_variance_factor(obs.camera_correlation_time_s, dt_s) - 1.0) *
                obs.cov_azel_correlated_rad2;
  }
  out.m.R = J_r * cov_r * J_r.transpose() + cov_azel;
  out.m.R = 0.5 * (out.m.R + out.m.R.transpose()).eval();
  out.valid = true;
  return out;
}

}  // namespace coopnav::estimator
