#include "coopnav/estimator/mechanization.hpp"

#include <cmath>

#include "coopnav/estimator/earth.hpp"

namespace coopnav::estimator {

Eigen::Vector3d transport_rate_ned_radps(double lat_rad, double height_m, const Eigen::Vector3d& v_ned_mps) {
  const earth::Radii r = earth::radii_of_curvature(lat_rad);
  const double rn_h = r.transverse_m + height_m;
  const double rm_h = r.meridian_m + height_m;
  return {v_ned_mps.y() / rn_h, -v_ned_mps.x() / rm_h, -v_ned_mps.y() * std::tan(lat_rad) / rn_h};
}

namespace {
Eigen::Quaterniond rotation_vector_to_quaternion(const Eigen::Vector3d& phi) {
  const double angle_sq = phi.squaredNorm();
  if (angle_sq < 1e-12) {  // series of cos(a/2) and sin(a/2)/a
    const double s = 0.5 - angle_sq / 48.0;
    return Eigen::Quaterniond(1.0 - angle_sq / 8.0, s * phi.x(), s * phi.y(), s * phi.z());
  }
  const double angle = std::sqrt(angle_sq);
  const double s = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * phi.x(), s * phi.y(), s * phi.z());
}
}  // namespace

void strapdown_step(NavState& x, const Eigen::Vector3d& f_b, const Eigen::Vector3d& w_ib_b, double dt) {
  const double lat = x.lat_rad;
  const double h = x.height_m;
  const Eigen::Vector3d v = x.v_ned_mps;
  const earth::Radii r = earth::radii_of_curvature(lat);
  const double rn_h = r.transverse_m + h;
  const double rm_h = r.meridian_m + h;
  const double sl = std::sin(lat), cl = std::cos(lat);

  const Eigen::Vector3d w_ie(earth::kRotationRate_radps * cl, 0.0, -earth::kRotationRate_radps * sl);
  const Eigen::Vector3d w_en(v.y() / rn_h, -v.x() / rm_h, -v.y() * sl / cl / rn_h);
  const Eigen::Vector3d w_in = w_ie + w_en;

  // Attitude: C_b^n(k+1) = exp(-[w_in dt x]) C_b^n(k) exp([w_ib dt x]).
  const Eigen::Vector3d dtheta = w_ib_b * dt;
  const Eigen::Vector3d dzeta = w_in * dt;
  const Eigen::Quaterniond q_old = x.q_nb;
  x.q_nb = (rotation_vector_to_quaternion(-dzeta) * q_old * rotation_vector_to_quaternion(dtheta)).normalized();

  // Velocity: specific force resolved with the mid-interval attitude (first order in the
  // rotation over the step), plus gravity and Coriolis/transport terms.
  const Eigen::Vector3d f_n0 = q_old * (f_b + 0.5 * dtheta.cross(f_b));
  const Eigen::Vector3d f_n = f_n0 - 0.5 * dzeta.cross(f_n0);
  const Eigen::Vector3d g = earth::gravity_ned_closed_form_mps2(lat, h);
  const Eigen::Vector3d a = f_n + g - (2.0 * w_ie + w_en).cross(v);
  x.v_ned_mps = v + a * dt;

  // Position: trapezoidal velocity, radii at the mid point.
  const Eigen::Vector3d v_mid = 0.5 * (v + x.v_ned_mps);
  const double h_new = h - v_mid.z() * dt;
  const double h_mid = 0.5 * (h + h_new);
  const double lat_new = lat + v_mid.x() / (r.meridian_m + h_mid) * dt;
  const double lat_mid = 0.5 * (lat + lat_new);
  const earth::Radii r_mid = earth::radii_of_curvature(lat_mid);
  x.lon_rad += v_mid.y() / ((r_mid.transverse_m + h_mid) * std::cos(lat_mid)) * dt;
  x.lat_rad = lat_new;
  x.height_m = h_new;
}

}  // namespace coopnav::estimator
