// A chief standing still, level, heading 30 deg, with two deputies 100 m away: the IMU, compass,
// fix and cooperative inputs such a vehicle gives, noise-free, on a simulated clock.
#pragma once

#include <cmath>
#include <string>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/cooperative_model.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/services/estimator/core.hpp"

namespace coopnav::estimator_service::testing {

using core::kDeg_rad;
constexpr std::int64_t kStart_ns = 1'300'000'000'000'000'000;
constexpr std::int64_t kImuDt_ns = 10'000'000;  // 100 Hz

struct StaticChief {
  double lat_rad = 40.0 * kDeg_rad, lon_rad = 14.0 * kDeg_rad, height_m = 100.0;
  double heading_rad = 30.0 * kDeg_rad;

  Eigen::Quaterniond q_nb() const {
    return Eigen::Quaterniond(Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()));
  }

  estimator::ImuSample imu(std::int64_t t_ns) const {
    const Eigen::Matrix3d C_bn = q_nb().toRotationMatrix().transpose();
    estimator::ImuSample s;
    s.t_gps_ns = t_ns;
    s.specific_force_b_mps2 = C_bn * -estimator::earth::gravity_ned_mps2(lat_rad, height_m);
    s.angular_rate_b_radps = C_bn * core::earth::earth_rate_ned_radps(lat_rad);
    return s;
  }
  MagInput compass(std::int64_t t_ns) const {
    MagInput m;
    m.t_gps_ns = t_ns;
    m.has_heading = true;
    m.heading_rad = heading_rad;
    m.heading_sigma_rad = 1.0 * kDeg_rad;
    return m;
  }
  FixInput fix(std::int64_t t_ns) const {
    FixInput f;
    f.t_gps_ns = t_ns;
    f.solver = "test";
    f.lat_rad = lat_rad;
    f.lon_rad = lon_rad;
    f.height_m = height_m;
    f.position_sigma_ned_m = Eigen::Vector3d::Constant(2.0);
    f.v_ned_mps = Eigen::Vector3d::Zero();
    f.velocity_sigma_ned_mps = Eigen::Vector3d::Constant(0.1);
    return f;
  }
  estimator::NavState truth(std::int64_t t_ns) const {
    estimator::NavState x;
    x.t_gps_ns = t_ns;
    x.lat_rad = lat_rad;
    x.lon_rad = lon_rad;
    x.height_m = height_m;
    x.q_nb = q_nb();
    return x;
  }
  // Deputy k at 100 m, spread in azimuth and a little above.
  Eigen::Vector3d r_sd_ned_m(int k) const {
    const double az = (k == 1 ? -20.0 : 25.0) * kDeg_rad + heading_rad;
    return Eigen::Vector3d(100.0 * std::cos(az), 100.0 * std::sin(az), -15.0 * k);
  }
  BaselineInput baseline(int k, std::int64_t t_ns) const {
    return BaselineInput{"deputy" + std::to_string(k), t_ns, r_sd_ned_m(k),
                         Eigen::Matrix3d::Identity() * 1e-4};
  }
  // The LOS the camera sees of the same deputy (eqs. 8-9 on the true state).
  LosInput los(int k, std::int64_t t_ns, const estimator::FilterConfig& config) const {
    estimator::CooperativeObs o;
    o.deputy_id = "deputy" + std::to_string(k);
    o.t_gps_ns = t_ns;
    o.r_sd_ned_m = r_sd_ned_m(k);
    const auto m = estimator::linearize_cooperative(truth(t_ns), o, config);
    LosInput l;
    l.deputy = o.deputy_id;
    l.t_gps_ns = t_ns;
    l.az_rad = m.azel_predicted_rad.x();
    l.el_rad = m.azel_predicted_rad.y();
    l.cov_azel_rad2 = Eigen::Matrix2d::Identity() * std::pow(0.02 * kDeg_rad, 2);
    return l;
  }
};

// A core of the chief aligning from its sensors, with a short window.
inline CoreConfig sensor_config() {
  CoreConfig c;
  c.vehicle = "chief";
  c.align.window_s = 2.0;
  c.align.coop_wait_s = 0.0;
  c.heading = HeadingSource::automatic;
  return c;
}

}  // namespace coopnav::estimator_service::testing
