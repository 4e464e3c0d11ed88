#include "coopnav/sim/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/rotation.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/imu_grade.hpp"
#include "coopnav/gnss/navigation_data.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;
using core::earth::kSpeedOfLight_mps;

using Rng = std::mt19937_64;

Eigen::Vector3d gaussian3(Rng& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return {n(rng), n(rng), n(rng)};
}

// First-order Gauss-Markov bias: b = b0 + m, m stationary with the stability figure.
struct GaussMarkov3 {
  Eigen::Vector3d turn_on, wander = Eigen::Vector3d::Zero();
  double phi = 1.0, drive_sigma = 0.0;
  GaussMarkov3(Rng& rng, double repeatability, double stability, double tau_s, double dt_s)
      : turn_on(gaussian3(rng, repeatability)) {
    phi = std::exp(-dt_s / tau_s);
    drive_sigma = stability * std::sqrt(1.0 - phi * phi);
    wander = gaussian3(rng, stability);
  }
  Eigen::Vector3d step(Rng& rng) {
    wander = phi * wander + gaussian3(rng, drive_sigma);
    return turn_on + wander;
  }
};

Eigen::Vector3d ecef_of(const TruthState& x) {
  return core::ecef_from_geodetic(x.lat_rad, x.lon_rad, x.height_m);
}

}  // namespace

Eigen::Matrix3d camera_C_bc(const CooperativeSetup& c) {
  const Eigen::Vector3d e = c.camera_euler_321_deg * kDeg_rad;
  // The camera frame is reached from body by the 3-2-1 rotation e, so q(e) takes camera vectors to
  // body (C_c^b in the paper's notation) and its transpose is the C_b^c returned here.
  return core::quaternion_from_euler_321(e.x(), e.y(), e.z()).toRotationMatrix().transpose();
}

Eigen::Matrix3d misaligned_C_bc(const Eigen::Matrix3d& C_bc, const Eigen::Vector3d& e_c_rad) {
  const double angle = e_c_rad.norm();
  if (angle == 0.0) return C_bc;
  return Eigen::AngleAxisd(angle, e_c_rad / angle).toRotationMatrix().transpose() * C_bc;
}

SensorStreams simulate_chief_sensors(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed) {
  Rng rng(seed * 0x9E3779B97F4A7C15ULL + 12345);
  std::normal_distribution<double> unit(0.0, 1.0);
  const VehicleSpec& chief = s.chief();
  const auto deputies = s.deputies();
  SensorStreams out;

  // --- IMU -----------------------------------------------------------------
  const estimator::ImuGradeSi g = estimator::to_si(s.imu.grade);
  const double dt = 1.0 / s.imu.rate_hz;
  const auto samples = static_cast<std::size_t>(std::floor(s.duration_s * s.imu.rate_hz + 1e-9));
  GaussMarkov3 accel_bias(rng, g.accel_bias_repeatability_mps2, g.accel_bias_stability_mps2,
                          s.imu.bias_correlation_time_s, dt);
  GaussMarkov3 gyro_bias(rng, g.gyro_bias_repeatability_radps, g.gyro_bias_stability_radps,
                         s.imu.bias_correlation_time_s, dt);
  const double sigma_f = g.velocity_random_walk_mps_per_sqrt_s / std::sqrt(dt);
  const double sigma_w = g.angular_random_walk_rad_per_sqrt_s / std::sqrt(dt);
  out.imu.reserve(samples);
  for (std::size_t k = 1; k <= samples; ++k) {
    ImuMeasurement m;
    m.t_s = static_cast<double>(k) * dt;
    // A sample stamped t covers (t - dt, t]: draw it at the interval's middle.
    const TruthState x = truth_at(*chief.path, s.origin, m.t_s - 0.5 * dt);
    m.true_accel_bias_b_mps2 = accel_bias.step(rng);
    m.true_gyro_bias_b_radps = gyro_bias.step(rng);
    m.specific_force_b_mps2 = x.specific_force_b_mps2 + m.true_accel_bias_b_mps2 + gaussian3(rng, sigma_f);
    m.angular_rate_b_radps = x.omega_ib_b_radps + m.true_gyro_bias_b_radps + gaussian3(rng, sigma_w);
    out.imu.push_back(m);
  }

  // --- magnetometer heading ------------------------------------------------
  const double mag_dt = 1.0 / s.magnetometer.rate_hz;
  for (double t = mag_dt; t <= s.duration_s + 1e-9; t += mag_dt) {
    const TruthState x = truth_at(*chief.path, s.origin, t);
    out.heading.push_back({t, core::wrap_pi(x.euler_321_rad.x() + s.magnetometer.heading_bias_deg * kDeg_rad +
                                            s.magnetometer.sigma_deg * kDeg_rad * unit(rng))});
  }

  // --- GNSS pseudoranges ---------------------------------------------------
  std::uniform_real_distribution<double> clock0(-3e5, 3e5);
  const double clock_bias0_m = clock0(rng);
  out.true_receiver_clock_bias_m0 = clock_bias0_m;
  const double gnss_dt = 1.0 / s.gnss.rate_hz;
  const gnss::GpsTimeNs t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  for (double t = gnss_dt; t <= s.duration_s + 1e-9; t += gnss_dt) {
    const TruthState x = truth_at(*chief.path, s.origin, t);
    const Eigen::Vector3d r_rx = ecef_of(x);
    const Eigen::Matrix3d C_ne = core::C_ne(x.lat_rad, x.lon_rad);
    const double clock_m = clock_bias0_m + s.gnss.receiver_clock_drift_mps * t;
    const gnss::GpsTimeNs t_rx_ns = t0_ns + static_cast<gnss::GpsTimeNs>(std::llround(t * 1e9));
    PseudorangeEpoch epoch;
    epoch.t_s = t;
    for (int prn = 1; prn <= 32; ++prn) {
      // One ephemeris evaluation per satellite and epoch, 75 ms before reception; the
      // light-time iteration then moves the satellite along its velocity (error < 0.1 mm).
      constexpr double kNominalTau_s = 0.075;
      const auto sat = nav.satellite_state({gnss::Constellation::gps, prn},
                                           t_rx_ns - static_cast<gnss::GpsTimeNs>(kNominalTau_s * 1e9));
      if (!sat) continue;
      double tau_s = kNominalTau_s;
      Eigen::Vector3d r_sat_tx = sat->r_ecef_m, r_sat_rot = sat->r_ecef_m;
      for (int it = 0; it < 3; ++it) {
        r_sat_tx = sat->r_ecef_m + sat->v_ecef_mps * (kNominalTau_s - tau_s);
        const double a = core::earth::kRotationRate_radps * tau_s;  // Earth rotation during flight (Sagnac)
        r_sat_rot = Eigen::AngleAxisd(-a, Eigen::Vector3d::UnitZ()) * r_sat_tx;
        tau_s = (r_sat_rot - r_rx).norm() / kSpeedOfLight_mps;
      }
      const double sat_clock_s = sat->clock_bias_s + sat->clock_drift_sps * (kNominalTau_s - tau_s);
      const Eigen::Vector3d los_ned = C_ne * (r_sat_rot - r_rx).normalized();
      const double elevation = -std::asin(los_ned.z());
      if (elevation < s.gnss.elevation_mask_deg * kDeg_rad) continue;
      Pseudorange p;
      p.prn = prn;
      p.r_sat_ecef_m = r_sat_tx;
      p.sat_clock_bias_m = sat_clock_s * kSpeedOfLight_mps;
      p.elevation_rad = elevation;
      p.pseudorange_m =
          tau_s * kSpeedOfLight_mps + clock_m - p.sat_clock_bias_m + s.gnss.pseudorange_sigma_m * unit(rng);
      epoch.satellites.push_back(p);
    }
    out.gnss.push_back(std::move(epoch));
  }

  // --- cooperative measurements (measurement level) -----------------------
  // Boresight calibration error, from its own stream so that the sigma changes no other draw.
  {
    Rng cal_rng(seed * 0xD1B54A32D192ED03ULL + 777);
    std::normal_distribution<double> cal_unit(0.0, 1.0);
    const double sigma = s.cooperative.camera_misalignment_sigma_deg * kDeg_rad;
    for (int i = 0; i < 3; ++i) out.true_camera_misalignment_c_rad[i] = sigma * cal_unit(cal_rng);
  }
  out.true_C_bc = misaligned_C_bc(camera_C_bc(s.cooperative), out.true_camera_misalignment_c_rad);
  const Eigen::Matrix3d& C_bc = out.true_C_bc;
  const double cam_sigma = s.cooperative.camera_sigma_deg * kDeg_rad;
  const double coop_dt = 1.0 / s.cooperative.rate_hz;
  // The engine reports the total error variance of each baseline; the filter treats it as white.
  const Eigen::Vector3d reported_var =
      s.cooperative.cdgnss_sigma_ned_m.cwiseAbs2() + s.cooperative.cdgnss_correlated_sigma_ned_m.cwiseAbs2();
  // Antenna errors: the chief's share of the variance is common to every baseline.
  const double share = s.cooperative.cdgnss_chief_variance_share;
  const Eigen::Vector3d sd_chief = s.cooperative.cdgnss_sigma_ned_m * std::sqrt(share);
  const Eigen::Vector3d sd_deputy = s.cooperative.cdgnss_sigma_ned_m * std::sqrt(1.0 - share);
  const Eigen::Vector3d sc_chief = s.cooperative.cdgnss_correlated_sigma_ned_m * std::sqrt(share);
  const Eigen::Vector3d sc_deputy = s.cooperative.cdgnss_correlated_sigma_ned_m * std::sqrt(1.0 - share);
  const double phi = std::exp(-coop_dt / s.cooperative.cdgnss_correlation_time_s);
  const double drive = std::sqrt(1.0 - phi * phi);
  auto draw = [&](const Eigen::Vector3d& sigma) {
    return Eigen::Vector3d(sigma.x() * unit(rng), sigma.y() * unit(rng), sigma.z() * unit(rng));
  };
  Eigen::Vector3d chief_correlated = draw(sc_chief);
  std::vector<Eigen::Vector3d> correlated(deputies.size());
  for (auto& c : correlated) c = draw(sc_deputy);
  const double cam_corr_sigma = s.cooperative.camera_correlated_sigma_deg * kDeg_rad;
  const double cam_phi = std::exp(-coop_dt / s.cooperative.camera_correlation_time_s);
  std::vector<Eigen::Vector2d> camera_correlated(deputies.size());
  for (auto& c : camera_correlated)
    c = Eigen::Vector2d(cam_corr_sigma * unit(rng), cam_corr_sigma * unit(rng));
  const double cam_var = cam_sigma * cam_sigma + cam_corr_sigma * cam_corr_sigma;
  for (double t = coop_dt; t <= s.duration_s + 1e-9; t += coop_dt) {
    const TruthState xs = truth_at(*chief.path, s.origin, t);
    const Eigen::Vector3d r_s = ecef_of(xs);
    const Eigen::Matrix3d C_ne = core::C_ne(xs.lat_rad, xs.lon_rad);
    const Eigen::Matrix3d C_bn = xs.q_nb.toRotationMatrix().transpose();  // NED -> body
    chief_correlated = phi * chief_correlated + drive * draw(sc_chief);
    const Eigen::Vector3d chief_error = chief_correlated + draw(sd_chief);
    for (std::size_t j = 0; j < deputies.size(); ++j) {
      const VehicleSpec* d = deputies[j];
      const TruthState xd = truth_at(*d->path, s.origin, t);
      Eigen::Vector3d& corr = correlated[j];
      corr = phi * corr + drive * draw(sc_deputy);
      CooperativeMeasurement m;
      m.t_s = t;
      m.delivered_t_s = t + s.cooperative.latency_s;
      m.deputy_id = d->id;
      m.true_r_sd_ned_m = C_ne * (ecef_of(xd) - r_s);  // baseline in NED at the chief
      // Camera: the exact LOS from the camera centre to the deputy (eq. 4) in the true (misaligned)
      // camera frame, plus IFOV noise.
      const Eigen::Vector3d u_c = C_bc * (C_bn * m.true_r_sd_ned_m - s.cooperative.r_sc_b_m);
      const Eigen::Vector2d azel = core::azimuth_elevation_rad(u_c);  // eq. (9)
      Eigen::Vector2d& cam_corr = camera_correlated[j];
      const double cam_drive = std::sqrt(1.0 - cam_phi * cam_phi) * cam_corr_sigma;
      cam_corr = cam_phi * cam_corr + Eigen::Vector2d(cam_drive * unit(rng), cam_drive * unit(rng));
      m.az_rad = azel.x() + cam_corr.x() + cam_sigma * unit(rng);
      m.el_rad = azel.y() + cam_corr.y() + cam_sigma * unit(rng);
      m.cov_azel_rad2 = Eigen::Matrix2d::Identity() * cam_var;
      m.r_sd_ned_m = m.true_r_sd_ned_m + (corr + draw(sd_deputy)) - chief_error;
      m.cov_r_sd_ned_m2 = reported_var.asDiagonal();
      m.cov_azel_correlated_rad2 = Eigen::Matrix2d::Identity() * cam_corr_sigma * cam_corr_sigma;
      m.camera_correlation_time_s = s.cooperative.camera_correlation_time_s;
      m.cov_r_sd_correlated_ned_m2 = s.cooperative.cdgnss_correlated_sigma_ned_m.cwiseAbs2().asDiagonal();
      m.cdgnss_correlation_time_s = s.cooperative.cdgnss_correlation_time_s;
      // Every draw above is made in or out of the deputy's window, so that a join or leave
      // removes measurements and changes no other draw.
      if (d->present_at(t)) out.cooperative.push_back(m);
    }
  }
  std::stable_sort(out.cooperative.begin(), out.cooperative.end(),
                   [](const auto& a, const auto& b) { return a.delivered_t_s < b.delivered_t_s; });
  return out;
}

}  // namespace coopnav::sim
