#include "coopnav/estimator/error_dynamics.hpp"

#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/rotation.hpp"
#include "error_dynamics_blocks.hpp"

namespace coopnav::estimator {

ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& f_b,
                                          const FilterConfig& config) {
  return error_dynamics_blocks(x, f_b, config, LocalEarth(x.lat_rad));
}

ErrorDynamicsBlocks error_dynamics_blocks(const NavState& x, const Eigen::Vector3d& f_b,
                                          const FilterConfig& config, const LocalEarth& e) {
  using namespace error_index;
  const double h = x.height_m;
  const Eigen::Vector3d& v = x.v_ned_mps;
  const double sl = e.sin_lat, cl = e.cos_lat, tl = sl / cl;
  const double rn_h = e.transverse_m + h, rm_h = e.meridian_m + h;
  // Derivatives of the radii with latitude.
  const double e2 = core::earth::kEccentricitySq;
  const double w2 = e.w2;
  const double d_rn = core::earth::kSemiMajorAxis_m * e2 * sl * cl / (w2 * e.w);
  const double d_rm = 3.0 * core::earth::kSemiMajorAxis_m * (1.0 - e2) * e2 * sl * cl / (w2 * w2 * e.w);
  const double W = core::earth::kRotationRate_radps;

  const Eigen::Vector3d w_ie(W * cl, 0.0, -W * sl);
  const Eigen::Vector3d w_en(v.y() / rn_h, -v.x() / rm_h, -v.y() * tl / rn_h);
  const Eigen::Vector3d w_in = w_ie + w_en;
  const Eigen::Matrix3d C_nb = x.q_nb.toRotationMatrix();  // body -> NED
  const Eigen::Vector3d f_n = C_nb * f_b;

  // Partials of the rates with position [lat, lon, h] and velocity.
  Eigen::Matrix3d d_wie_dp = Eigen::Matrix3d::Zero();
  d_wie_dp.col(0) = Eigen::Vector3d(-W * sl, 0.0, -W * cl);
  Eigen::Matrix3d d_wen_dp = Eigen::Matrix3d::Zero();
  d_wen_dp.col(0) = Eigen::Vector3d(-v.y() * d_rn / (rn_h * rn_h), v.x() * d_rm / (rm_h * rm_h),
                                    -v.y() * (1.0 / (cl * cl) / rn_h - tl * d_rn / (rn_h * rn_h)));
  d_wen_dp.col(2) =
      Eigen::Vector3d(-v.y() / (rn_h * rn_h), v.x() / (rm_h * rm_h), v.y() * tl / (rn_h * rn_h));
  Eigen::Matrix3d d_wen_dv = Eigen::Matrix3d::Zero();
  d_wen_dv(0, 1) = 1.0 / rn_h;
  d_wen_dv(1, 0) = -1.0 / rm_h;
  d_wen_dv(2, 1) = -tl / rn_h;

  ErrorDynamicsBlocks b;
  // Position: lat' = vn / (R_M + h), lon' = ve / ((R_N + h) cos lat), h' = -vd.
  b.pp.setZero();
  b.pp(0, 0) = -v.x() * d_rm / (rm_h * rm_h);
  b.pp(0, 2) = -v.x() / (rm_h * rm_h);
  b.pp(1, 0) = v.y() * (tl / (rn_h * cl) - d_rn / (rn_h * rn_h * cl));
  b.pp(1, 2) = -v.y() / (rn_h * rn_h * cl);
  b.pv.setZero();
  b.pv(0, 0) = 1.0 / rm_h;
  b.pv(1, 1) = 1.0 / (rn_h * cl);
  b.pv(2, 2) = -1.0;

  // Velocity: v' = C_b^n (f~ - b_a) + g - (2 w_ie + w_en) x v.
  const earth::GravityGradient gg = gravity_gradient_closed_form(e, h);
  Eigen::Matrix3d dg_dp = Eigen::Matrix3d::Zero();
  dg_dp(2, 0) = gg.d_down_d_lat_mps2_per_rad;
  dg_dp(2, 2) = gg.d_down_d_height_per_s2;
  dg_dp(0, 2) = gg.d_north_d_height_per_s2;
  b.vp = core::skew(v) * (2.0 * d_wie_dp + d_wen_dp) + dg_dp;
  b.vv = -core::skew(2.0 * w_ie + w_en) + core::skew(v) * d_wen_dv;
  b.vr = -core::skew(f_n);
  b.vba = -C_nb;

  // Attitude: rho' = -w_in x rho - C_b^n db_g - d w_in (Farrell's rho, eq. 6 convention).
  b.rp = -(d_wie_dp + d_wen_dp);
  b.rv = -d_wen_dv;
  b.rr = -core::skew(w_in);
  b.rbg = -C_nb;

  // First-order Gauss-Markov biases; the receiver clock's bias' = drift is applied directly.
  b.inv_tau_accel = 1.0 / config.accel_bias_tau_s;
  b.inv_tau_gyro = 1.0 / config.gyro_bias_tau_s;
  return b;
}

ErrorCovariance error_dynamics_jacobian(const NavState& x, const Eigen::Vector3d& f_b,
                                        const Eigen::Vector3d& /*w_ib_b*/, const FilterConfig& config) {
  using namespace error_index;
  const ErrorDynamicsBlocks b = error_dynamics_blocks(x, f_b, config);
  ErrorCovariance F = ErrorCovariance::Zero();
  F.block<3, 3>(kPosition, kPosition) = b.pp;
  F.block<3, 3>(kPosition, kVelocity) = b.pv;
  F.block<3, 3>(kVelocity, kPosition) = b.vp;
  F.block<3, 3>(kVelocity, kVelocity) = b.vv;
  F.block<3, 3>(kVelocity, kAttitude) = b.vr;
  F.block<3, 3>(kVelocity, kAccelBias) = b.vba;
  F.block<3, 3>(kAttitude, kPosition) = b.rp;
  F.block<3, 3>(kAttitude, kVelocity) = b.rv;
  F.block<3, 3>(kAttitude, kAttitude) = b.rr;
  F.block<3, 3>(kAttitude, kGyroBias) = b.rbg;
  F.block<3, 3>(kAccelBias, kAccelBias) = -b.inv_tau_accel * Eigen::Matrix3d::Identity();
  F.block<3, 3>(kGyroBias, kGyroBias) = -b.inv_tau_gyro * Eigen::Matrix3d::Identity();
  F(kClockBias, kClockDrift) = 1.0;
  return F;
}

ProcessNoiseTerms process_noise_terms(const NavState& x, const FilterConfig& config, double dt) {
  return process_noise_terms(x, config, dt, LocalEarth(x.lat_rad));
}

ProcessNoiseTerms process_noise_terms(const NavState& x, const FilterConfig& config, double dt,
                                      const LocalEarth& e) {
  ProcessNoiseTerms q;
  const double vrw2 =
      config.imu.velocity_random_walk_mps_per_sqrt_s * config.imu.velocity_random_walk_mps_per_sqrt_s;
  const double arw2 =
      config.imu.angular_random_walk_rad_per_sqrt_s * config.imu.angular_random_walk_rad_per_sqrt_s;
  // White accelerometer noise enters velocity as C_b^n w_a; isotropic, so C Q C^T = q I.
  q.velocity = vrw2 * dt;
  q.attitude = arw2 * dt;
  // Position picks up the integrated velocity noise (geodetic units): VRW^2 dt^3/3 and dt^2/2.
  const Eigen::Vector3d to_geodetic(1.0 / (e.meridian_m + x.height_m),
                                    1.0 / ((e.transverse_m + x.height_m) * e.cos_lat), -1.0);
  q.position = vrw2 * dt * dt * dt / 3.0 * to_geodetic.cwiseProduct(to_geodetic);
  q.position_velocity = vrw2 * dt * dt / 2.0 * to_geodetic;
  // Gauss-Markov: Q_d = sigma^2 (1 - exp(-2 dt / tau)).
  const double sa = config.imu.accel_bias_stability_mps2, sg = config.imu.gyro_bias_stability_radps;
  q.accel_bias = sa * sa * -std::expm1(-2.0 * dt / config.accel_bias_tau_s);
  q.gyro_bias = sg * sg * -std::expm1(-2.0 * dt / config.gyro_bias_tau_s);
  // Two-state clock.
  const double sf = config.clock_white_frequency_psd_m2ps, sgc = config.clock_random_walk_frequency_psd_m2ps3;
  q.clock_bias = sf * dt + sgc * dt * dt * dt / 3.0;
  q.clock_bias_drift = sgc * dt * dt / 2.0;
  q.clock_drift = sgc * dt;
  return q;
}

void add_process_noise(const ProcessNoiseTerms& q, ErrorCovariance& P) {
  using namespace error_index;
  for (int i = 0; i < 3; ++i) {
    P(kPosition + i, kPosition + i) += q.position(i);
    P(kPosition + i, kVelocity + i) += q.position_velocity(i);
    P(kVelocity + i, kPosition + i) += q.position_velocity(i);
    P(kVelocity + i, kVelocity + i) += q.velocity;
    P(kAttitude + i, kAttitude + i) += q.attitude;
    P(kAccelBias + i, kAccelBias + i) += q.accel_bias;
    P(kGyroBias + i, kGyroBias + i) += q.gyro_bias;
  }
  P(kClockBias, kClockBias) += q.clock_bias;
  P(kClockBias, kClockDrift) += q.clock_bias_drift;
  P(kClockDrift, kClockBias) += q.clock_bias_drift;
  P(kClockDrift, kClockDrift) += q.clock_drift;
}

ErrorCovariance discrete_process_noise(const NavState& x, const FilterConfig& config, double dt) {
  ErrorCovariance Q = ErrorCovariance::Zero();
  add_process_noise(process_noise_terms(x, config, dt), Q);
  return Q;
}

}  // namespace coopnav::estimator
