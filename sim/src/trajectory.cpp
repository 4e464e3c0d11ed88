#include "coopnav/sim/trajectory.hpp"

#include <cmath>
#include <numbers>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/rotation.hpp"
#include "coopnav/estimator/earth.hpp"

namespace coopnav::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Body rate relative to NED from 3-2-1 Euler angle rates.
Eigen::Vector3d omega_nb_b(const Eigen::Vector3d& e, const Eigen::Vector3d& rate) {
  const double sphi = std::sin(e.z()), cphi = std::cos(e.z());
  const double sth = std::sin(e.y()), cth = std::cos(e.y());
  const double psi_dot = rate.x(), th_dot = rate.y(), phi_dot = rate.z();
  return {phi_dot - psi_dot * sth, th_dot * cphi + psi_dot * cth * sphi,
          -th_dot * sphi + psi_dot * cth * cphi};
}

struct Geodetic {
  double lat, lon, h;
  Eigen::Vector3d v_ned;
};

// Geodetic position and exact NED velocity of a local offset and its rate.
Geodetic to_geodetic(const GeodeticOrigin& o, const Eigen::Vector3d& r, const Eigen::Vector3d& v) {
  const core::earth::Radii r0 = core::earth::radii_of_curvature(o.lat_rad);
  const double north_scale = r0.meridian_m + o.height_m;
  const double east_scale = (r0.transverse_m + o.height_m) * std::cos(o.lat_rad);
  Geodetic g;
  g.lat = o.lat_rad + r.x() / north_scale;
  g.lon = o.lon_rad + r.y() / east_scale;
  g.h = o.height_m - r.z();
  const core::earth::Radii rr = core::earth::radii_of_curvature(g.lat);
  // v_n = (R_M + h) dlat/dt, v_e = (R_N + h) cos(lat) dlon/dt, v_d = -dh/dt
  g.v_ned = Eigen::Vector3d((rr.meridian_m + g.h) * v.x() / north_scale,
                            (rr.transverse_m + g.h) * std::cos(g.lat) * v.y() / east_scale, v.z());
  return g;
}

class LinePath final : public Path {
 public:
  explicit LinePath(const LineParams& p) : p_(p) {}
  PathSample at(double t) const override {
    const Eigen::Vector3d along(std::cos(p_.course_rad), std::sin(p_.course_rad), 0.0);
    const Eigen::Vector3d across(-std::sin(p_.course_rad), std::cos(p_.course_rad), 0.0);
    const double wl = kTwoPi / p_.lateral_period_s;
    PathSample s;
    s.r_ned_m =
        p_.r0_ned_m + along * (p_.speed_mps * t) + across * (p_.lateral_amplitude_m * std::sin(wl * t));
    s.v_ned_mps = along * p_.speed_mps + across * (p_.lateral_amplitude_m * wl * std::cos(wl * t));
    const double heading_rate = p_.heading_period_s > 0.0 ? kTwoPi / p_.heading_period_s : 0.0;
    const double wp = kTwoPi / p_.pitch_period_s, wr = kTwoPi / p_.roll_period_s;
    s.euler_321_rad = {p_.heading0_rad + heading_rate * t, p_.pitch_amplitude_rad * std::sin(wp * t),
                       p_.roll_amplitude_rad * std::sin(wr * t)};
    s.euler_rate_321_radps = {heading_rate, p_.pitch_amplitude_rad * wp * std::cos(wp * t),
                              p_.roll_amplitude_rad * wr * std::cos(wr * t)};
    return s;
  }

 private:
  LineParams p_;
};

class CirclePath final : public Path {
 public:
  explicit CirclePath(const CircleParams& p) : p_(p) {}
  PathSample at(double t) const override {
    const double w = kTwoPi / p_.period_s;
    const double a = p_.phase0_rad + w * t;
    PathSample s;
    s.r_ned_m = p_.centre_ned_m + p_.radius_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    s.v_ned_mps = p_.radius_m * w * Eigen::Vector3d(-std::sin(a), std::cos(a), 0.0);
    if (p_.fixed_heading) {
      s.euler_321_rad = {p_.heading_rad, 0.0, 0.0};
    } else {
      s.euler_321_rad = {a + 0.5 * std::numbers::pi, 0.0, 0.0};  // along the tangent
      s.euler_rate_321_radps = {w, 0.0, 0.0};
    }
    return s;
  }

 private:
  CircleParams p_;
};

class OffsetPath final : public Path {
 public:
  OffsetPath(std::shared_ptr<const Path> base, const Eigen::Vector3d& offset)
      : base_(std::move(base)), offset_(offset) {}
  PathSample at(double t) const override {
    PathSample s = base_->at(t);
    s.r_ned_m += offset_;
    return s;
  }

 private:
  std::shared_ptr<const Path> base_;
  Eigen::Vector3d offset_;
};

}  // namespace

std::unique_ptr<Path> make_line(const LineParams& p) { return std::make_unique<LinePath>(p); }
std::unique_ptr<Path> make_circle(const CircleParams& p) { return std::make_unique<CirclePath>(p); }
std::unique_ptr<Path> make_offset(std::shared_ptr<const Path> base, const Eigen::Vector3d& offset_ned_m) {
  return std::make_unique<OffsetPath>(std::move(base), offset_ned_m);
}

TruthState truth_at(const Path& path, const GeodeticOrigin& origin, double t_s) {
  const PathSample s = path.at(t_s);
  const Geodetic g = to_geodetic(origin, s.r_ned_m, s.v_ned_mps);

  // Acceleration: central difference of the exact velocity. Velocities are a few
  // m/s, so a 1 ms step leaves ~1e-12 m/s^2 of rounding and no visible truncation.
  constexpr double kStep_s = 1e-3;
  const PathSample before = path.at(t_s - kStep_s), after = path.at(t_s + kStep_s);
  const Eigen::Vector3d v_before = to_geodetic(origin, before.r_ned_m, before.v_ned_mps).v_ned;
  const Eigen::Vector3d v_after = to_geodetic(origin, after.r_ned_m, after.v_ned_mps).v_ned;

  TruthState x;
  x.t_s = t_s;
  x.lat_rad = g.lat;
  x.lon_rad = g.lon;
  x.height_m = g.h;
  x.r_ned_m = s.r_ned_m;
  x.v_ned_mps = g.v_ned;
  x.a_ned_mps2 = (v_after - v_before) / (2.0 * kStep_s);
  x.euler_321_rad = s.euler_321_rad;
  x.q_nb = core::quaternion_from_euler_321(s.euler_321_rad.x(), s.euler_321_rad.y(), s.euler_321_rad.z());
  x.omega_nb_b_radps = omega_nb_b(s.euler_321_rad, s.euler_rate_321_radps);

  // Farrell: dv/dt = C_b^n f - (2 w_ie + w_en) x v + g  =>  f = C_n^b (dv/dt + (2 w_ie + w_en) x v - g)
  const core::earth::Radii r = core::earth::radii_of_curvature(g.lat);
  const Eigen::Vector3d w_ie = core::earth::earth_rate_ned_radps(g.lat);
  const Eigen::Vector3d w_en(g.v_ned.y() / (r.transverse_m + g.h), -g.v_ned.x() / (r.meridian_m + g.h),
                             -g.v_ned.y() * std::tan(g.lat) / (r.transverse_m + g.h));
  const Eigen::Matrix3d C_n2b = x.q_nb.toRotationMatrix().transpose();  // C_n^b
  const Eigen::Vector3d g_ned = estimator::earth::gravity_ned_mps2(g.lat, g.h);
  x.specific_force_b_mps2 = C_n2b * (x.a_ned_mps2 + (2.0 * w_ie + w_en).cross(g.v_ned) - g_ned);
  x.omega_ib_b_radps = x.omega_nb_b_radps + C_n2b * (w_ie + w_en);
  return x;
}

}  // namespace coopnav::sim
