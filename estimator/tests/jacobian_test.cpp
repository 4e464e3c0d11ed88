// Every Jacobian against central differences of the nonlinear model at random states:
// F against an independent implementation of the continuous-time navigation equations,
// each H against the model's own residual, including near-singular camera geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/rotation.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/cooperative_model.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/estimator/error_dynamics.hpp"
#include "coopnav/estimator/magnetometer_model.hpp"
#include "coopnav/estimator/non_holonomic_model.hpp"
#include "coopnav/estimator/position_velocity_model.hpp"
#include "coopnav/estimator/pseudorange_model.hpp"
#include "coopnav/estimator/zero_velocity_model.hpp"
#include "random_nav_state.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;

// Perturbation size and scale (to metres for the angles of position) of each error component.
ErrorVector step_sizes(const NavState& x) {
  ErrorVector e;
  const double r = 6.4e6;
  e << 1.0 / r, 1.0 / (r * std::cos(x.lat_rad)), 1.0, 1e-2, 1e-2, 1e-2, 1e-5, 1e-5, 1e-5, 1e-4, 1e-4, 1e-4,
      1e-6, 1e-6, 1e-6, 1.0, 1e-2;
  return e;
}

// ---- continuous-time navigation equations, written independently of the library ----------
struct Rates {
  Eigen::Vector3d p_dot, v_dot;
  Eigen::Matrix3d C_dot;
  Eigen::Vector3d ba_dot, bg_dot;
  double cb_dot, cd_dot;
};

Rates rates(const NavState& x, const Eigen::Vector3d& f_meas, const Eigen::Vector3d& w_meas,
            const FilterConfig& cfg) {
  const core::earth::Radii r = core::earth::radii_of_curvature(x.lat_rad);
  const double rm = r.meridian_m + x.height_m, rn = r.transverse_m + x.height_m;
  const Eigen::Vector3d& v = x.v_ned_mps;
  const double W = core::earth::kRotationRate_radps;
  const Eigen::Vector3d w_ie(W * std::cos(x.lat_rad), 0.0, -W * std::sin(x.lat_rad));
  const Eigen::Vector3d w_en(v.y() / rn, -v.x() / rm, -v.y() * std::tan(x.lat_rad) / rn);
  const Eigen::Matrix3d C = x.q_nb.toRotationMatrix();
  Rates d;
  d.p_dot = Eigen::Vector3d(v.x() / rm, v.y() / (rn * std::cos(x.lat_rad)), -v.z());
  d.v_dot = C * (f_meas - x.accel_bias_b_mps2) + earth::gravity_ned_closed_form_mps2(x.lat_rad, x.height_m) -
            (2.0 * w_ie + w_en).cross(v);
  d.C_dot = C * core::skew(w_meas - x.gyro_bias_b_radps) - core::skew(w_ie + w_en) * C;
  d.ba_dot = -x.accel_bias_b_mps2 / cfg.accel_bias_tau_s;
  d.bg_dot = -x.gyro_bias_b_radps / cfg.gyro_bias_tau_s;
  d.cb_dot = x.clock_drift_mps;
  d.cd_dot = 0.0;
  return d;
}

// d/dt of error_between(truth, estimate) when both follow the navigation equations.
ErrorVector error_rate(const NavState& truth, const NavState& est, const Eigen::Vector3d& f,
                       const Eigen::Vector3d& w, const FilterConfig& cfg) {
  using namespace error_index;
  const Rates a = rates(truth, f, w, cfg), b = rates(est, f, w, cfg);
  ErrorVector e;
  e.segment<3>(kPosition) = a.p_dot - b.p_dot;
  e.segment<3>(kVelocity) = a.v_dot - b.v_dot;
  // R(rho) = C_true C_est^T, so dR/dt = C_true' C_est^T + C_true C_est'^T; rho' is its axial part.
  const Eigen::Matrix3d Ct = truth.q_nb.toRotationMatrix(), Ce = est.q_nb.toRotationMatrix();
  const Eigen::Matrix3d R_dot = a.C_dot * Ce.transpose() + Ct * b.C_dot.transpose();
  const Eigen::Matrix3d A = 0.5 * (R_dot - R_dot.transpose());
  e.segment<3>(kAttitude) = Eigen::Vector3d(A(2, 1), A(0, 2), A(1, 0));
  e.segment<3>(kAccelBias) = a.ba_dot - b.ba_dot;
  e.segment<3>(kGyroBias) = a.bg_dot - b.bg_dot;
  e(kClockBias) = a.cb_dot - b.cb_dot;
  e(kClockDrift) = a.cd_dot - b.cd_dot;
  return e;
}

TEST(Jacobian, ErrorDynamicsMatchesCentralDifferences) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  FilterConfig cfg;
  cfg.accel_bias_tau_s = 300.0;
  cfg.gyro_bias_tau_s = 500.0;
  for (int trial = 0; trial < 8; ++trial) {
    const NavState x = testing::random_nav_state(rng);
    const Eigen::Vector3d f_meas(2.0 * n(rng), 2.0 * n(rng), -9.8 + n(rng));
    const Eigen::Vector3d w_meas(0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng));
    const ErrorCovariance F =
        error_dynamics_jacobian(x, f_meas - x.accel_bias_b_mps2, w_meas - x.gyro_bias_b_radps, cfg);
    const ErrorVector h = step_sizes(x);
    // Scale position rows/columns to metres so one tolerance fits every entry.
    ErrorVector s = ErrorVector::Ones();
    s(0) = 6.4e6;
    s(1) = 6.4e6 * std::cos(x.lat_rad);
    for (int i = 0; i < kErrorStateDim; ++i) {
      ErrorVector d = ErrorVector::Zero();
      d(i) = h(i);
      const ErrorVector col = (error_rate(inject_error(x, d), x, f_meas, w_meas, cfg) -
                               error_rate(inject_error(x, -d), x, f_meas, w_meas, cfg)) /
                              (2.0 * h(i));
      for (int j = 0; j < kErrorStateDim; ++j) {
        const double numeric = s(j) * col(j) / s(i);
        const double analytic = s(j) * F(j, i) / s(i);
        EXPECT_NEAR(analytic, numeric, 1e-8 + 1e-5 * std::abs(numeric))
            << "trial " << trial << " F(" << j << "," << i << ")";
      }
    }
  }
}

// H = -d(residual)/d(dx) by central differences of the model's own residual.
template <class ResidualFn>
Eigen::MatrixXd numeric_H(const NavState& x, int rows, ResidualFn&& residual) {
  const ErrorVector h = step_sizes(x);
  Eigen::MatrixXd H(rows, kErrorStateDim);
  for (int i = 0; i < kErrorStateDim; ++i) {
    ErrorVector d = ErrorVector::Zero();
    d(i) = h(i);
    H.col(i) = -(residual(inject_error(x, d)) - residual(inject_error(x, -d))) / (2.0 * h(i));
  }
  return H;
}

void expect_jacobian_near(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric, double rel,
                          const char* what) {
  const double scale = numeric.cwiseAbs().maxCoeff();
  for (int r = 0; r < analytic.rows(); ++r)
    for (int c = 0; c < analytic.cols(); ++c)
      EXPECT_NEAR(analytic(r, c), numeric(r, c), rel * (scale + std::abs(numeric(r, c))))
          << what << " H(" << r << "," << c << ")";
}

TEST(Jacobian, MagnetometerHeading) {
  std::mt19937 rng(11);
  FilterConfig cfg;
  cfg.magnetic_declination_rad = 0.1;
  for (int trial = 0; trial < 10; ++trial) {
    const NavState x = testing::random_nav_state(rng);
    const double z = euler_321_rad(x.q_nb)(0) - 0.1 + 0.01;
    const auto H = linearize_magnetometer_heading(x, z, 0.01, cfg).H;
    const Eigen::MatrixXd Hn = numeric_H(x, 1, [&](const NavState& s) {
      return Eigen::VectorXd(linearize_magnetometer_heading(s, z, 0.01, cfg).residual);
    });
    expect_jacobian_near(H, Hn, 1e-6, "magnetometer");
  }
}

TEST(Jacobian, ZeroVelocity) {
  std::mt19937 rng(12);
  const NavState x = testing::random_nav_state(rng);
  const Eigen::MatrixXd Hn = numeric_H(
      x, 3, [&](const NavState& s) { return Eigen::VectorXd(linearize_zero_velocity(s, 0.1).residual); });
  expect_jacobian_near(linearize_zero_velocity(x, 0.1).H, Hn, 1e-8, "zupt");
}

TEST(Jacobian, NonHolonomic) {
  std::mt19937 rng(13);
  for (int k = 0; k < 4; ++k) {
    const NavState x = testing::random_nav_state(rng);
    const Eigen::MatrixXd Hn = numeric_H(x, 2, [&](const NavState& s) {
      return Eigen::VectorXd(linearize_non_holonomic(s, 0.1, 0.2).residual);
    });
    expect_jacobian_near(linearize_non_holonomic(x, 0.1, 0.2).H, Hn, 1e-7, "nhc");
  }
  // By hand: level, heading east, moving north at 3 m/s -> lateral body velocity -3 m/s.
  NavState x;
  x.q_nb = q_nb_from_euler_321(0.5 * std::numbers::pi, 0.0, 0.0);
  x.v_ned_mps = Eigen::Vector3d(3.0, 0.0, 0.0);
  const NonHolonomicMeasurement m = linearize_non_holonomic(x, 0.1, 0.2);
  EXPECT_NEAR(m.residual(0), 3.0, 1e-12);
  EXPECT_NEAR(m.residual(1), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.R(0, 0), 0.01);
  EXPECT_DOUBLE_EQ(m.R(1, 1), 0.04);
}

TEST(Jacobian, PositionVelocityWithLeverArm) {
  std::mt19937 rng(13);
  FilterConfig cfg;
  cfg.r_antenna_b_m = Eigen::Vector3d(0.4, -0.2, -0.9);
  const Eigen::Vector3d w(0.2, -0.1, 0.5);
  for (int trial = 0; trial < 5; ++trial) {
    const NavState x = testing::random_nav_state(rng);
    PositionVelocityObs obs;
    obs.lat_rad = x.lat_rad + 1e-6;
    obs.lon_rad = x.lon_rad - 1e-6;
    obs.height_m = x.height_m + 2.0;
    obs.has_velocity = true;
    obs.v_ned_mps = x.v_ned_mps + Eigen::Vector3d(0.1, 0.2, -0.1);
    PositionVelocityMeasurement m;
    linearize_position_velocity(x, w, obs, cfg, m);
    const Eigen::MatrixXd Hn = numeric_H(x, 6, [&](const NavState& s) {
      PositionVelocityMeasurement ms;
      linearize_position_velocity(s, w, obs, cfg, ms);
      return Eigen::VectorXd(ms.residual);
    });
    expect_jacobian_near(m.H, Hn, 1e-5, "position/velocity");
  }
}

TEST(Jacobian, PseudorangeAndDopplerWithLeverArm) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FilterConfig cfg;
  cfg.r_antenna_b_m = Eigen::Vector3d(0.1, 0.3, -0.5);
  cfg.elevation_mask_rad = -1.0;        // keep every satellite so the rows line up
  cfg.apply_troposphere_model = false;  // its height and elevation dependence is left out of H
  for (int trial = 0; trial < 5; ++trial) {
    const NavState x = testing::random_nav_state(rng);
    const Eigen::Vector3d r_rx = core::ecef_from_geodetic(x.lat_rad, x.lon_rad, x.height_m);
    std::vector<PseudorangeObs> obs;
    for (int k = 0; k < 8; ++k) {
      PseudorangeObs o;
      o.sat_id = k;
      // Satellites above the local horizon, one near the zenith (high elevation).
      const Eigen::Vector3d dir_ned =
          k == 0 ? Eigen::Vector3d(0.01, 0.0, -1.0).normalized()
                 : Eigen::Vector3d(u(rng), u(rng), -0.2 - 0.8 * std::abs(u(rng))).normalized();
      o.r_sat_ecef_m = r_rx + core::C_en(x.lat_rad, x.lon_rad) * dir_ned * 2.2e7;
      o.pseudorange_m = 2.2e7 + x.clock_bias_m + 5.0 * u(rng);
      o.has_doppler = true;
      o.v_sat_ecef_mps = Eigen::Vector3d(3000.0 * u(rng), 3000.0 * u(rng), 1000.0 * u(rng));
      o.range_rate_mps = 100.0 * u(rng);
      obs.push_back(o);
    }
    PseudorangeMeasurement m;
    std::array<PseudorangeRowInfo, kMaxPseudorangeRows> info{};
    const int rows = linearize_pseudoranges(x, obs, cfg, m, info);
    ASSERT_EQ(rows, 16);
    const Eigen::MatrixXd Hn = numeric_H(x, rows, [&](const NavState& s) {
      PseudorangeMeasurement ms;
      std::array<PseudorangeRowInfo, kMaxPseudorangeRows> is{};
      linearize_pseudoranges(s, obs, cfg, ms, is);
      return Eigen::VectorXd(ms.residual);
    });
    expect_jacobian_near(m.H, Hn, 1e-6, "pseudorange");
  }
}

CooperativeObs obs_towards(const NavState& x, const FilterConfig& cfg, const Eigen::Vector3d& r_sd_ned) {
  CooperativeObs o;
  o.deputy_id = "d1";
  o.r_sd_ned_m = r_sd_ned;
  o.cov_r_sd_ned_m2 = Eigen::Matrix3d::Identity() * 1e-4;
  o.cov_azel_rad2 = Eigen::Matrix2d::Identity() * 1e-8;
  // Camera LOS = exact prediction plus a small offset.
  const Eigen::Vector3d u = cfg.C_bc * (x.q_nb.conjugate() * r_sd_ned - cfg.r_sc_b_m);
  const Eigen::Vector2d ae = core::azimuth_elevation_rad(u);
  o.az_rad = ae(0) + 1e-4;
  o.el_rad = ae(1) - 1e-4;
  return o;
}

TEST(Jacobian, CooperativeIncludingNearSingularGeometry) {
  std::mt19937 rng(15);
  FilterConfig cfg;
  cfg.C_bc = q_nb_from_euler_321(0.2, -0.1, 0.05).toRotationMatrix().transpose();
  cfg.r_sc_b_m = Eigen::Vector3d(0.3, 0.1, -0.05);
  for (int trial = 0; trial < 6; ++trial) {
    const NavState x = testing::random_nav_state(rng);
    const Eigen::Matrix3d C_nb = x.q_nb.toRotationMatrix();
    const Eigen::Matrix3d C_nc = (cfg.C_bc * C_nb.transpose()).transpose();  // CRF -> NED
    // Deputy directions in the CRF: generic, near the boresight, and at high elevation (80, 88 deg).
    for (const Eigen::Vector3d& dir_c :
         {Eigen::Vector3d(1.0, 0.5, -0.2), Eigen::Vector3d(1.0, 1e-4, -1e-4),
          Eigen::Vector3d(std::cos(80 * kDeg_rad), 0.0, -std::sin(80 * kDeg_rad)),
          Eigen::Vector3d(0.3 * std::cos(88 * kDeg_rad), std::cos(88 * kDeg_rad),
                          -std::sin(88 * kDeg_rad))}) {
      for (double range : {40.0, 100.0}) {
        const Eigen::Vector3d r_sd = C_nc * dir_c.normalized() * range;
        const CooperativeObs o = obs_towards(x, cfg, r_sd);
        const CooperativeMeasurement c = linearize_cooperative(x, o, cfg);
        ASSERT_TRUE(c.valid);
        const Eigen::MatrixXd Hn = numeric_H(x, 2, [&](const NavState& s) {
          return Eigen::VectorXd(linearize_cooperative(s, o, cfg).m.residual);
        });
        expect_jacobian_near(c.m.H, Hn, 1e-5, "cooperative");
      }
    }
  }
}

// R_j of eq. (11): J Sigma J^T + camera covariance, with J = d xi / d r_sd by central differences.
TEST(Jacobian, CooperativeCovarianceUsesFullCdgnssCovariance) {
  std::mt19937 rng(16);
  FilterConfig cfg;
  cfg.r_sc_b_m = Eigen::Vector3d(0.2, -0.1, 0.0);
  const NavState x = testing::random_nav_state(rng);
  const Eigen::Vector3d r_sd = x.q_nb * Eigen::Vector3d(80.0, 30.0, -20.0);
  CooperativeObs o = obs_towards(x, cfg, r_sd);
  Eigen::Matrix3d A;
  A << 0.02, 0.005, -0.01, 0.0, 0.03, 0.004, 0.0, 0.0, 0.05;
  o.cov_r_sd_ned_m2 = A * A.transpose();  // correlated, not diagonal
  Eigen::Matrix<double, 2, 3> J;
  for (int k = 0; k < 3; ++k) {
    CooperativeObs p = o, m = o;
    p.r_sd_ned_m(k) += 1e-4;
    m.r_sd_ned_m(k) -= 1e-4;
    J.col(k) = (linearize_cooperative(x, p, cfg).azel_predicted_rad -
                linearize_cooperative(x, m, cfg).azel_predicted_rad) /
               2e-4;
  }
  const Eigen::Matrix2d R_expected = J * o.cov_r_sd_ned_m2 * J.transpose() + o.cov_azel_rad2;
  const Eigen::Matrix2d R = linearize_cooperative(x, o, cfg).m.R;
  EXPECT_LT((R - R_expected).norm(), 1e-6 * R_expected.norm());
}

// Eq. (11) by hand: forward camera, chief level heading north, deputy due north at range r:
// u = [1 0 0], dAz/du = [0 1 0], dEl/du = [0 0 -1], [u x] gives H_rho = [[0 0 -1], [0 -1 0]];
// du/dr = diag(0, 1, 1) / r so R = diag(sigma_e^2, sigma_d^2) / r^2 + sigma_cam^2 I.
TEST(CooperativeModel, ReproducesEquation11ByHand) {
  FilterConfig cfg;
  NavState x;
  x.lat_rad = 0.7;
  CooperativeObs o;
  const double r = 100.0;
  o.r_sd_ned_m = Eigen::Vector3d(r, 0.0, 0.0);
  o.cov_r_sd_ned_m2 = Eigen::Vector3d(0.04 * 0.04, 0.02 * 0.02, 0.03 * 0.03).asDiagonal();
  o.cov_r_sd_ned_m2(0, 1) = o.cov_r_sd_ned_m2(1, 0) = 0.0004;  // n-e correlation: no effect here
  const double s_cam = 0.03 * kDeg_rad;
  o.cov_azel_rad2 = Eigen::Matrix2d::Identity() * s_cam * s_cam;
  o.az_rad = 0.001;
  o.el_rad = -0.002;
  const CooperativeMeasurement c = linearize_cooperative(x, o, cfg);
  ASSERT_TRUE(c.valid);
  Eigen::Matrix<double, 2, 3> H_expected;
  H_expected << 0.0, 0.0, -1.0, 0.0, -1.0, 0.0;
  EXPECT_LT((c.H_rho - H_expected).norm(), 1e-12);
  EXPECT_NEAR(c.m.residual(0), 0.001, 1e-12);
  EXPECT_NEAR(c.m.residual(1), -0.002, 1e-12);
  EXPECT_NEAR(c.m.R(0, 0), 0.02 * 0.02 / (r * r) + s_cam * s_cam, 1e-15);
  EXPECT_NEAR(c.m.R(1, 1), 0.03 * 0.03 / (r * r) + s_cam * s_cam, 1e-15);
  EXPECT_NEAR(c.m.R(0, 1), 0.0, 1e-15);
  // A camera lever arm r_sc shifts the predicted LOS by -C_bc r_sc / |r_sd| (eq. 5).
  cfg.r_sc_b_m = Eigen::Vector3d(0.0, 1.0, 0.0);
  const CooperativeMeasurement l = linearize_cooperative(x, o, cfg);
  EXPECT_NEAR(l.azel_predicted_rad(0), std::atan2(-1.0 / r, 1.0), 1e-12);
  // Degenerate: zero baseline, and a LOS along CRF axis 3 (no azimuth).
  o.r_sd_ned_m.setZero();
  EXPECT_FALSE(linearize_cooperative(x, o, cfg).valid);
  o.r_sd_ned_m = Eigen::Vector3d(0.0, 0.0, 50.0);
  cfg.r_sc_b_m.setZero();
  EXPECT_FALSE(linearize_cooperative(x, o, cfg).valid);
}

}  // namespace
}  // namespace coopnav::estimator
