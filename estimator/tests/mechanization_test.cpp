#include "coopnav/estimator/mechanization.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/earth.hpp"
#include "ideal_imu.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;
constexpr double kEps = 2.220446049250313e-16;

NavState start_state(double lat_deg, double h_m, double heading_deg, double pitch_deg, double roll_deg) {
  NavState x;
  x.lat_rad = lat_deg * kDeg_rad;
  x.lon_rad = 14.0 * kDeg_rad;
  x.height_m = h_m;
  x.q_nb = q_nb_from_euler_321(heading_deg * kDeg_rad, pitch_deg * kDeg_rad, roll_deg * kDeg_rad);
  return x;
}

// A perfect IMU at rest: the inputs cancel gravity and Earth rate exactly, so only rounding
// moves the state. Bound: the attitude picks up at most c eps per step (c ~ 10 operations), so
// after N steps the tilt is below N c eps; a tilt eps_t leaks g eps_t into the horizontal
// acceleration (no credit taken for the Schuler loop), and each step adds at most c eps g dt of
// its own: |dv| <= g (N c eps) T + N c eps g dt, times cosh(T / 570 s) for the vertical channel's
// instability (e-folding sqrt(R / 2g)); the position drift is at most |dv| T.
TEST(Mechanization, StationaryPerfectImuStaysPut) {
  const NavState x0 = start_state(40.8, 20.0, 30.0, 5.0, -3.0);
  NavState x = x0;
  const double dt = 0.005, T = 600.0;
  const int n = static_cast<int>(T / dt);
  const ImuSample imu = test::ideal_imu(0, x0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  for (int k = 0; k < n; ++k) strapdown_step(x, imu.specific_force_b_mps2, imu.angular_rate_b_radps, dt);
  const double tilt_bound = n * 10.0 * kEps;
  const double v_bound = (9.81 * tilt_bound * T + n * 10.0 * kEps * 9.81 * dt) * std::cosh(T / 570.0);
  const double p_bound = v_bound * T;
  EXPECT_LT(x.v_ned_mps.norm(), v_bound);
  const Eigen::Vector3d dp_m((x.lat_rad - x0.lat_rad) * 6.36e6, (x.lon_rad - x0.lon_rad) * 4.9e6,
                             x.height_m - x0.height_m);
  EXPECT_LT(dp_m.norm(), p_bound) << dp_m.transpose();
  EXPECT_LT(Eigen::AngleAxisd(x.q_nb * x0.q_nb.conjugate()).angle(), tilt_bound);
}

// Eastward along the equator (a geodesic): constant IMU inputs, lon(t) = lon0 + V t / (a + h).
TEST(Mechanization, EquatorGreatCircleMatchesAnalytic) {
  NavState x0 = start_state(0.0, 100.0, 90.0, 0.0, 0.0);
  const double V = 50.0;
  x0.v_ned_mps = Eigen::Vector3d(0.0, V, 0.0);
  const ImuSample imu = test::ideal_imu(0, x0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  NavState x = x0;
  const double dt = 0.005, T = 300.0;
  for (int k = 0; k < static_cast<int>(T / dt); ++k)
    strapdown_step(x, imu.specific_force_b_mps2, imu.angular_rate_b_radps, dt);
  const double r = core::earth::kSemiMajorAxis_m + x0.height_m;
  const double lon_expected = x0.lon_rad + V * T / r;
  // Constant inputs and a trapezoidal position update: errors are rounding-level (mm at 15 km).
  EXPECT_NEAR((x.lon_rad - lon_expected) * r, 0.0, 1e-3);
  EXPECT_NEAR(x.lat_rad * r, 0.0, 1e-3);
  EXPECT_NEAR(x.height_m, x0.height_m, 1e-3);
  EXPECT_NEAR((x.v_ned_mps - x0.v_ned_mps).norm(), 0.0, 1e-6);
  EXPECT_NEAR(euler_321_rad(x.q_nb)(0), 90.0 * kDeg_rad, 1e-9);
}

// Constant-rate level turn at constant speed: v(t) = V [cos psi, sin psi, 0], psi = psi0 + r t.
// Velocity and heading are analytic; the position reference integrates the geodetic kinematics
// of the analytic velocity with RK4 at a fine step.
TEST(Mechanization, ConstantRateTurnMatchesAnalytic) {
  const double V = 10.0, rate = 0.1, psi0 = 0.3, dt = 0.005, T = 120.0;
  auto velocity = [&](double t) {
    const double psi = psi0 + rate * t;
    return Eigen::Vector3d(V * std::cos(psi), V * std::sin(psi), 0.0);
  };
  auto kinematics = [](const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    const core::earth::Radii r = core::earth::radii_of_curvature(p.x());
    return Eigen::Vector3d(v.x() / (r.meridian_m + p.z()),
                           v.y() / ((r.transverse_m + p.z()) * std::cos(p.x())), -v.z());
  };
  auto truth_at = [&](const Eigen::Vector3d& p, double t) {
    NavState s;
    s.lat_rad = p.x();
    s.lon_rad = p.y();
    s.height_m = p.z();
    s.v_ned_mps = velocity(t);
    s.q_nb = q_nb_from_euler_321(psi0 + rate * t, 0.0, 0.0);
    return s;
  };
  Eigen::Vector3d p(45.0 * kDeg_rad, 7.0 * kDeg_rad, 50.0);
  NavState x = truth_at(p, 0.0);
  const int n = static_cast<int>(T / dt);
  for (int k = 0; k < n; ++k) {
    const double t0 = k * dt, h = 0.5 * dt;
    // RK4 over the two half steps; keep the mid point for the IMU sample.
    Eigen::Vector3d mid;
    for (int half = 0; half < 2; ++half) {
      const double ta = t0 + half * h;
      const Eigen::Vector3d k1 = kinematics(p, velocity(ta));
      const Eigen::Vector3d k2 = kinematics(p + 0.5 * h * k1, velocity(ta + 0.5 * h));
      const Eigen::Vector3d k3 = kinematics(p + 0.5 * h * k2, velocity(ta + 0.5 * h));
      const Eigen::Vector3d k4 = kinematics(p + h * k3, velocity(ta + h));
      p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      if (half == 0) mid = p;
    }
    const double tm = t0 + h;
    const Eigen::Vector3d v_dot =
        V * rate * Eigen::Vector3d(-std::sin(psi0 + rate * tm), std::cos(psi0 + rate * tm), 0.0);
    const ImuSample imu = test::ideal_imu(0, truth_at(mid, tm), v_dot, Eigen::Vector3d(0.0, 0.0, rate));
    strapdown_step(x, imu.specific_force_b_mps2, imu.angular_rate_b_radps, dt);
  }
  const NavState truth = truth_at(p, T);
  const Eigen::Vector3d dp_m((x.lat_rad - truth.lat_rad) * 6.37e6, (x.lon_rad - truth.lon_rad) * 4.5e6,
                             x.height_m - truth.height_m);
  // Mid-point sampled inputs held over 5 ms: second-order errors, well under a centimetre here.
  EXPECT_LT(dp_m.norm(), 0.01) << dp_m.transpose();
  EXPECT_LT((x.v_ned_mps - truth.v_ned_mps).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(x.q_nb * truth.q_nb.conjugate()).angle(), 1e-6);
}

TEST(NavState, EulerRoundTripAndInjectionInverse) {
  const Eigen::Quaterniond q = q_nb_from_euler_321(2.5, -0.4, 1.1);
  const Eigen::Vector3d e = euler_321_rad(q);
  EXPECT_NEAR(e(0), 2.5, 1e-12);
  EXPECT_NEAR(e(1), -0.4, 1e-12);
  EXPECT_NEAR(e(2), 1.1, 1e-12);
  NavState x = start_state(40.0, 10.0, 10.0, 2.0, 1.0);
  x.v_ned_mps = Eigen::Vector3d(1.0, 2.0, 3.0);
  ErrorVector dx;
  for (int i = 0; i < kErrorStateDim; ++i) dx(i) = 1e-3 * (i + 1) * (i % 2 ? 1 : -1);
  dx.head<2>() *= 1e-5;
  const ErrorVector back = error_between(inject_error(x, dx), x);
  EXPECT_LT((back - dx).norm(), 1e-12);
}

TEST(Earth, ClosedFormGravityMatchesGeographicLib) {
  for (double lat_deg : {0.0, 17.0, 40.1, 62.5, 89.0})
    for (double h : {-100.0, 0.0, 20.0, 1000.0, 9000.0}) {
      const Eigen::Vector3d a = earth::gravity_ned_closed_form_mps2(lat_deg * kDeg_rad, h);
      const Eigen::Vector3d b = earth::gravity_ned_mps2(lat_deg * kDeg_rad, h);
      EXPECT_NEAR(a.z(), b.z(), 1e-6) << lat_deg << " " << h;
      EXPECT_NEAR(a.x(), b.x(), 1e-6) << lat_deg << " " << h;
      EXPECT_EQ(a.y(), 0.0);
    }
}

}  // namespace
}  // namespace coopnav::estimator
