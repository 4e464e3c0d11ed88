// Test and benchmark helper: a seeded simulated flight of the chief with two deputies, giving
// noisy IMU samples (Table 1 grade: white noise + Gauss-Markov biases), loose GNSS position and
// velocity, magnetometer heading and one cooperative observation per deputy (eq. 9 LOS and a
// noisy CDGNSS baseline), with the truth for NEES.
#pragma once

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/estimator/mechanization.hpp"
#include "ideal_imu.hpp"

namespace coopnav::estimator::test {

struct SimulatedFlight {
  static constexpr std::int64_t kT0 = 1'400'000'000'000'000'000;
  static constexpr std::int64_t kImuStepNs = 5'000'000;  // 200 Hz

  FilterConfig config;
  InitialSigmas sigmas;
  NavState truth;
  NavState initial_estimate;
  std::mt19937 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  double speed_mps = 5.0;
  double range_m = 100.0, mu_rad = 0.0, delta_chi_rad = core::deg_to_rad(70.0);
  double sigma_cam_rad = core::deg_to_rad(0.03);
  Eigen::Vector3d sigma_cdgnss_ned_m{0.02, 0.02, 0.04};
  double sigma_mag_rad = core::deg_to_rad(1.0);
  double mag_bias_rad = 0.0;
  double sigma_pos_m = 1.0, sigma_vel_mps = 0.05;

  explicit SimulatedFlight(unsigned seed) : rng(seed) {
    sigmas.attitude_rad = Eigen::Vector3d(0.01, 0.01, 0.03);
    sigmas.position_ned_m.setConstant(2.0);
    sigmas.velocity_ned_mps.setConstant(0.2);
    truth.t_gps_ns = kT0;
    truth.lat_rad = core::deg_to_rad(40.8);
    truth.lon_rad = core::deg_to_rad(14.25);
    truth.height_m = 20.0;
    truth.q_nb = q_nb_from_euler_321(0.5 * std::numbers::pi, 0.0, 0.0);  // nose east (Fig. 3)
    truth.v_ned_mps = Eigen::Vector3d(0.0, speed_mps, 0.0);
    for (int i = 0; i < 3; ++i) {
      truth.accel_bias_b_mps2(i) = sigmas.accel_bias_mps2(i) * normal(rng);
      truth.gyro_bias_b_radps(i) = sigmas.gyro_bias_radps(i) * normal(rng);
    }
    // The filter starts at the truth minus an error drawn from its own initial covariance.
    ErrorVector e = ErrorVector::Zero();
    const core::earth::Radii r = core::earth::radii_of_curvature(truth.lat_rad);
    e(0) = sigmas.position_ned_m.x() * normal(rng) / r.meridian_m;
    e(1) = sigmas.position_ned_m.y() * normal(rng) / (r.transverse_m * std::cos(truth.lat_rad));
    e(2) = sigmas.position_ned_m.z() * normal(rng);
    for (int i = 0; i < 3; ++i) {
      e(3 + i) = sigmas.velocity_ned_mps(i) * normal(rng);
      e(6 + i) = sigmas.attitude_rad(i) * normal(rng);
      e(9 + i) = truth.accel_bias_b_mps2(i);
      e(12 + i) = truth.gyro_bias_b_radps(i);
    }
    NavState est = truth;
    est.accel_bias_b_mps2.setZero();
    est.gyro_bias_b_radps.setZero();
    // est = truth (-) e  <=>  truth = est (+) e, for the kinematic part.
    ErrorVector kin = e;
    kin.segment<6>(9).setZero();
    ErrorVector neg = -kin;
    initial_estimate = inject_error(est, neg);
    initial_estimate.accel_bias_b_mps2.setZero();
    initial_estimate.gyro_bias_b_radps.setZero();
  }

  // Advances the truth one IMU step and returns the measured sample.
  ImuSample step() {
    const double dt = kImuStepNs * 1e-9;
    const ImuSample ideal =
        ideal_imu(truth.t_gps_ns + kImuStepNs, truth, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    ImuSample measured = ideal;
    const double sf = config.imu.velocity_random_walk_mps_per_sqrt_s / std::sqrt(dt);
    const double sw = config.imu.angular_random_walk_rad_per_sqrt_s / std::sqrt(dt);
    for (int i = 0; i < 3; ++i) {
      measured.specific_force_b_mps2(i) += truth.accel_bias_b_mps2(i) + sf * normal(rng);
      measured.angular_rate_b_radps(i) += truth.gyro_bias_b_radps(i) + sw * normal(rng);
    }
    strapdown_step(truth, ideal.specific_force_b_mps2, ideal.angular_rate_b_radps, dt);
    truth.t_gps_ns += kImuStepNs;
    const double phi_a = std::exp(-dt / config.accel_bias_tau_s),
                 phi_g = std::exp(-dt / config.gyro_bias_tau_s);
    const double qa = config.imu.accel_bias_stability_mps2 * std::sqrt(1.0 - phi_a * phi_a);
    const double qg = config.imu.gyro_bias_stability_radps * std::sqrt(1.0 - phi_g * phi_g);
    for (int i = 0; i < 3; ++i) {
      truth.accel_bias_b_mps2(i) = phi_a * truth.accel_bias_b_mps2(i) + qa * normal(rng);
      truth.gyro_bias_b_radps(i) = phi_g * truth.gyro_bias_b_radps(i) + qg * normal(rng);
    }
    return measured;
  }

  CooperativeObs cooperative(int deputy) {
    const double heading = euler_321_rad(truth.q_nb)(0);
    const double beta = heading + (deputy == 0 ? -0.5 : 0.5) * delta_chi_rad;
    const Eigen::Vector3d r_sd =
        range_m * Eigen::Vector3d(std::cos(mu_rad) * std::cos(beta), std::cos(mu_rad) * std::sin(beta),
                                  -std::sin(mu_rad));
    CooperativeObs o;
    o.deputy_id = deputy == 0 ? "deputy-1" : "deputy-2";
    o.t_gps_ns = truth.t_gps_ns;
    const Eigen::Vector3d r_cd_b = truth.q_nb.conjugate() * r_sd - config.r_sc_b_m;
    const Eigen::Vector2d azel = core::azimuth_elevation_rad(config.C_bc * r_cd_b);
    o.az_rad = azel(0) + sigma_cam_rad * normal(rng);
    o.el_rad = azel(1) + sigma_cam_rad * normal(rng);
    o.cov_azel_rad2 = Eigen::Matrix2d::Identity() * sigma_cam_rad * sigma_cam_rad;
    for (int i = 0; i < 3; ++i) o.r_sd_ned_m(i) = r_sd(i) + sigma_cdgnss_ned_m(i) * normal(rng);
    o.cov_r_sd_ned_m2 = sigma_cdgnss_ned_m.array().square().matrix().asDiagonal();
    return o;
  }

  PositionVelocityObs position_velocity() {
    PositionVelocityObs o;
    o.t_gps_ns = truth.t_gps_ns;
    const core::earth::Radii r = core::earth::radii_of_curvature(truth.lat_rad);
    o.lat_rad = truth.lat_rad + sigma_pos_m * normal(rng) / r.meridian_m;
    o.lon_rad = truth.lon_rad + sigma_pos_m * normal(rng) / (r.transverse_m * std::cos(truth.lat_rad));
    o.height_m = truth.height_m + sigma_pos_m * normal(rng);
    o.cov_position_ned_m2 = Eigen::Matrix3d::Identity() * sigma_pos_m * sigma_pos_m;
    o.has_velocity = true;
    for (int i = 0; i < 3; ++i) o.v_ned_mps(i) = truth.v_ned_mps(i) + sigma_vel_mps * normal(rng);
    o.cov_velocity_ned_m2ps2 = Eigen::Matrix3d::Identity() * sigma_vel_mps * sigma_vel_mps;
    return o;
  }

  double magnetic_heading() {
    return euler_321_rad(truth.q_nb)(0) + mag_bias_rad + sigma_mag_rad * normal(rng);
  }
};

// NEES of the 15 navigation and bias states (the clock is not simulated here), computed on the
// correlation matrix so the badly scaled geodetic position does not hurt the inversion.
inline double nees15(const CooperativeFilter& f, const NavState& truth) {
  const ErrorVector e = error_between(truth, f.state());
  const Eigen::Matrix<double, 15, 15> P = f.covariance().topLeftCorner<15, 15>();
  const Eigen::Matrix<double, 15, 1> d = P.diagonal().cwiseSqrt();
  const Eigen::Matrix<double, 15, 1> z = e.head<15>().cwiseQuotient(d);
  const Eigen::Matrix<double, 15, 15> corr =
      d.cwiseInverse().asDiagonal() * P * d.cwiseInverse().asDiagonal();
  return z.dot(corr.ldlt().solve(z));
}

}  // namespace coopnav::estimator::test
