#include "coopnav/estimator/mechanization.hpp"

#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/estimator/earth.hpp"
#include "error_dynamics_blocks.hpp"
#include "local_earth.hpp"

namespace coopnav::estimator {

Eigen::Vector3d transport_rate_ned_radps(double lat_rad, double height_m, const Eigen::Vector3d& v_ned_mps) {
  const core::earth::Radii r = core::earth::radii_of_curvature(lat_rad);
  const double rn_h = r.transverse_m + height_m;
  const double rm_h = r.meridian_m + height_m;
  return {v_ned_mps.y() / rn_h, -v_ned_mps.x() / rm_h, -v_ned_mps.y() * std::tan(lat_rad) / rn_h};
}

namespace {
Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& phi) {
  const double a2 = phi.squaredNorm();
  if (a2 < 1e-4) {
    // Series of cos(a/2) and sin(a/2)/a to a^4: the first dropped terms are a^6 / 46080 and
    // a^6 / 645120, below 1e-16 for a < 0.01 rad (every IMU step), and no trigonometry.
    const double a4 = a2 * a2;
    const double s = 0.5 - a2 / 48.0 + a4 / 3840.0;
    return Eigen::Quaterniond(1.0 - a2 / 8.0 + a4 / 384.0, s * phi.x(), s * phi.y(), s * phi.z());
  }
  const double angle = std::sqrt(a2);
  const double s = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * phi.x(), s * phi.y(), s * phi.z());
}
}  // namespace

void strapdown_step(NavState& x, const Eigen::Vector3d& f_b, const Eigen::Vector3d& w_ib_b, double dt) {
  strapdown_step(x, f_b, w_ib_b, dt, LocalEarth(x.lat_rad));
}

void strapdown_step(NavState& x, const Eigen::Vector3d& f_b, const Eigen::Vector3d& w_ib_b, double dt,
                    const LocalEarth& e) {
  const double lat = x.lat_rad;
  const double h = x.height_m;
  const Eigen::Vector3d v = x.v_ned_mps;
  const double rn_h = e.transverse_m + h;
  const double rm_h = e.meridian_m + h;
  const double sl = e.sin_lat, cl = e.cos_lat;

  const Eigen::Vector3d w_ie(core::earth::kRotationRate_radps * cl, 0.0,
                             -core::earth::kRotationRate_radps * sl);
  const Eigen::Vector3d w_en(v.y() / rn_h, -v.x() / rm_h, -v.y() * sl / cl / rn_h);
  const Eigen::Vector3d w_in = w_ie + w_en;

  // Attitude: C_b^n(k+1) = exp(-[w_in dt x]) C_b^n(k) exp([w_ib dt x]).
  const Eigen::Vector3d dtheta = w_ib_b * dt;
  const Eigen::Vector3d dzeta = w_in * dt;
  const Eigen::Quaterniond q_old = x.q_nb;
  x.q_nb =
      (rotation_vector_to_quaternion(-dzeta) * q_old * rotation_vector_to_quaternion(dtheta)).normalized();

  // Velocity: specific force resolved with the mid-interval attitude (first order in the
  // rotation over the step), plus gravity and Coriolis/transport terms.
  const Eigen::Vector3d f_n0 = q_old * (f_b + 0.5 * dtheta.cross(f_b));
  const Eigen::Vector3d f_n = f_n0 - 0.5 * dzeta.cross(f_n0);
  const Eigen::Vector3d g = gravity_ned_closed_form_mps2(e, h);
  const Eigen::Vector3d a = f_n + g - (2.0 * w_ie + w_en).cross(v);
  x.v_ned_mps = v + a * dt;

  // Position: trapezoidal velocity, radii at the mid point.
  const Eigen::Vector3d v_mid = 0.5 * (v + x.v_ned_mps);
  const double h_new = h - v_mid.z() * dt;
  const double h_mid = 0.5 * (h + h_new);
  const double lat_new = lat + v_mid.x() / (e.meridian_m + h_mid) * dt;
  // sin and cos at the mid latitude lat + d: second-order expansion for the small d of an IMU
  // step (the dropped d^3 / 6 is below 2e-13 for |d| < 1e-4 rad, 600 m), exact otherwise.
  const double d = 0.5 * (lat_new - lat);
  double s_mid, c_mid;
  if (std::abs(d) < 1e-4) {
    const double half_d2 = 0.5 * d * d;
    s_mid = sl * (1.0 - half_d2) + cl * d;
    c_mid = cl * (1.0 - half_d2) - sl * d;
  } else {
    s_mid = std::sin(lat + d);
    c_mid = std::cos(lat + d);
  }
  const double rn_mid =
      core::earth::kSemiMajorAxis_m / std::sqrt(1.0 - core::earth::kEccentricitySq * s_mid * s_mid);
  x.lon_rad += v_mid.y() / ((rn_mid + h_mid) * c_mid) * dt;
  x.lat_rad = lat_new;
  x.height_m = h_new;
}

}  // namespace coopnav::estimator
