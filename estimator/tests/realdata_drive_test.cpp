// Real data: ublox_icm_drive (car, ICM-45686 MEMS IMU at 100 Hz, u-blox RTK 4 Hz). Loose
// coupling (RTK position and velocity) with simulated 15 s GNSS outages starting 40 s after the
// first GNSS epoch and every 45 s; the horizontal error at the end of each outage is scored
// against the RTK solution. Frames and time offsets follow the data's README.txt. The car's
// non-holonomic constraint (zero lateral/vertical body velocity, sigma 0.1 m/s, 10 Hz while moving)
// is applied throughout; COOPNAV_DRIVE_NHC_SIGMA overrides the sigma (0 switches it off).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/alignment.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/testing/data.hpp"
#include "realdata_imu.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;
constexpr int kGpsWeek = 2374;
constexpr double kImuTimeOffset_s = -0.125;    // README: logging latency, added to the IMU stamps
constexpr double kGeoidUndulation_m = -21.39;  // ellipsoidal = hMSL - 21.39 m

std::int64_t to_ns(double tow_s) { return testing_data::gps_ns(kGpsWeek, tow_s); }

struct GnssEpoch {
  double tow_s;
  double lat_deg, lon_deg, h_ellipsoid_m;
  double sdn, sde, sdu;
  Eigen::Vector3d v_ned;
  double sdvn, sdve, sdvu;
};

std::vector<GnssEpoch> read_pos(const std::string& path) {
  std::ifstream in(path);
  std::vector<GnssEpoch> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    std::string date, time;
    GnssEpoch e{};
    double q, ns, sdne, sdeu, sdun, age, ratio, vn, ve, vu;
    ss >> date >> time >> e.lat_deg >> e.lon_deg >> e.h_ellipsoid_m >> q >> ns >> e.sdn >> e.sde >> e.sdu >>
        sdne >> sdeu >> sdun >> age >> ratio >> vn >> ve >> vu >> e.sdvn >> e.sdve >> e.sdvu;
    if (!ss) continue;
    const int hh = std::stoi(time.substr(0, 2)), mm = std::stoi(time.substr(3, 2));
    const double sec = std::stod(time.substr(6));
    // 2025/07/08 is the Tuesday of GPS week 2374 (day 2).
    e.tow_s = 2 * 86400.0 + hh * 3600.0 + mm * 60.0 + sec;
    e.h_ellipsoid_m += kGeoidUndulation_m;
    e.v_ned = Eigen::Vector3d(vn, ve, -vu);
    out.push_back(e);
  }
  return out;
}

std::vector<ImuSample> read_imu(const std::string& path, const Eigen::Matrix3d& C_bs) {
  return testing_data::read_imu_csv(path, C_bs, kGpsWeek, kImuTimeOffset_s);
}

TEST(RealDataDrive, LooseCouplingOutageDriftAgainstRtk) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "imu_gnss/ublox_icm_drive");
  COOPNAV_REQUIRE_DATA(dir, "imu_gnss/ublox_icm_drive");
  // README: f_b = C f_s with C = Groves' Euler_to_CTM(rpy = [180, -6.79, 185.35] deg), i.e. the
  // transpose of C_b^n for those 3-2-1 angles.
  const Eigen::Matrix3d C_bs = q_nb_from_euler_321(185.35 * kDeg_rad, -6.79 * kDeg_rad, 180.0 * kDeg_rad)
                                   .toRotationMatrix()
                                   .transpose();
  const std::vector<GnssEpoch> gnss = read_pos((*dir / "gnss_1934_sf.pos").string());
  const std::vector<ImuSample> imu = read_imu((*dir / "imu_1934_gpst.csv").string(), C_bs);
  ASSERT_GT(gnss.size(), 2000u);
  ASSERT_GT(imu.size(), 50000u);

  // ICM-45686 noise from the README's repository config (70 ug/rtHz, 0.0038 dps/rtHz), inflated
  // for the car's vibration: 3x on the accelerometers, 15x on the gyros (the setting whose GNSS
  // NIS per row is near 1 on this drive).
  FilterConfig cfg;
  cfg.imu.velocity_random_walk_mps_per_sqrt_s = 2.0e-3;
  cfg.imu.angular_random_walk_rad_per_sqrt_s = 1.0e-3;
  cfg.imu.accel_bias_stability_mps2 = 0.01;
  cfg.imu.gyro_bias_stability_radps = 1e-4;
  cfg.accel_bias_tau_s = 300.0;
  cfg.gyro_bias_tau_s = 300.0;
  cfg.bias_estimates_decay = true;  // MEMS without a turn-on figure: the whole bias is zero-mean Gauss-Markov
  cfg.r_antenna_b_m = Eigen::Vector3d(0.0, -0.05, 0.0);
  cfg.use_cooperative = false;
  cfg.use_pseudoranges = false;
  cfg.use_magnetometer = false;

  // Static alignment over the first 20 s (the car stands still for ~38 s).
  const double t_gnss0 = gnss.front().tow_s;
  std::vector<ImuSample> still;
  for (const ImuSample& s : imu)
    if (s.t_gps_ns < to_ns(gnss.front().tow_s + 20.0)) still.push_back(s);
  const auto align = align_static(still, gnss.front().lat_deg * kDeg_rad, 0.0);
  ASSERT_TRUE(align.has_value());

  auto outage_index = [&](double tow) {
    const double rel = tow - t_gnss0, end = gnss.back().tow_s - t_gnss0;
    for (int k = 0;; ++k) {
      const double start = 40.0 + 45.0 * k;
      if (start + 45.0 > end - 30.0) return -1;
      if (rel >= start && rel < start + 15.0) return k;
    }
  };

  CooperativeFilter f(cfg);
  NavState x0;
  x0.t_gps_ns = still.back().t_gps_ns;
  x0.lat_rad = gnss.front().lat_deg * kDeg_rad;
  x0.lon_rad = gnss.front().lon_deg * kDeg_rad;
  x0.height_m = gnss.front().h_ellipsoid_m;
  x0.q_nb = align->q_nb;
  x0.gyro_bias_b_radps = align->gyro_bias_b_radps;
  InitialSigmas sig;
  sig.position_ned_m.setConstant(0.1);
  sig.velocity_ned_mps.setConstant(0.05);
  sig.attitude_rad = Eigen::Vector3d(0.02, 0.02, 3.0);  // heading unknown until the car moves
  sig.accel_bias_mps2.setConstant(0.05);
  sig.gyro_bias_radps.setConstant(0.002);
  ASSERT_TRUE(f.initialize(x0, sig));

  bool heading_aligned = false;
  const char* nhc_env = std::getenv("COOPNAV_DRIVE_NHC_SIGMA");
  const double nhc_sigma_mps = nhc_env ? std::atof(nhc_env) : 0.1;
  std::vector<double> drift_m;
  int last_outage = -1;
  std::size_t i_imu = 0;
  double rms_sum = 0.0;
  int rms_n = 0;
  for (std::size_t g = 0; g < gnss.size(); ++g) {
    const GnssEpoch& e = gnss[g];
    const std::int64_t t = to_ns(e.tow_s);
    while (i_imu < imu.size() && imu[i_imu].t_gps_ns <= t) {
      if (imu[i_imu].t_gps_ns > f.state().t_gps_ns) {
        f.propagate(imu[i_imu]);
        // Non-holonomic constraint at 10 Hz once moving (with or without GNSS).
        if (nhc_sigma_mps > 0.0 && heading_aligned && i_imu % 10 == 0 &&
            f.state().v_ned_mps.head<2>().norm() > 1.0)
          f.update_non_holonomic(imu[i_imu].t_gps_ns, nhc_sigma_mps, nhc_sigma_mps);
      }
      ++i_imu;
    }
    if (t <= x0.t_gps_ns) continue;
    const int outage = outage_index(e.tow_s);
    const double speed = std::hypot(e.v_ned.x(), e.v_ned.y());
    // Score the previous outage at its end: horizontal error against RTK.
    if (last_outage >= 0 && outage != last_outage) {
      const NavState& s = f.state();
      const core::earth::Radii r = core::earth::radii_of_curvature(s.lat_rad);
      const double dn = (e.lat_deg * kDeg_rad - s.lat_rad) * (r.meridian_m + s.height_m);
      const double de =
          (e.lon_deg * kDeg_rad - s.lon_rad) * (r.transverse_m + s.height_m) * std::cos(s.lat_rad);
      drift_m.push_back(std::hypot(dn, de));
      std::printf("outage %d (t = %.0f..%.0f s): horizontal error at end %.2f m%s\n", last_outage,
                  40.0 + 45.0 * last_outage, 55.0 + 45.0 * last_outage, drift_m.back(),
                  heading_aligned ? "" : " (before heading alignment)");
    }
    last_outage = outage;
    if (outage >= 0) continue;  // GNSS withheld
    if (!heading_aligned && speed > 1.0) {
      // In-motion heading: the car's course over ground (no side slip) replaces the unknown heading.
      NavState s = f.state();
      const Eigen::Vector3d e321 = euler_321_rad(s.q_nb);
      s.q_nb = q_nb_from_euler_321(std::atan2(e.v_ned.y(), e.v_ned.x()), e321(1), e321(2));
      s.lat_rad = e.lat_deg * kDeg_rad;
      s.lon_rad = e.lon_deg * kDeg_rad;
      s.height_m = e.h_ellipsoid_m;
      s.v_ned_mps = e.v_ned;
      InitialSigmas again = sig;
      again.attitude_rad = Eigen::Vector3d(0.01, 0.01, 0.05);
      again.accel_bias_mps2.setConstant(0.03);
      again.gyro_bias_radps.setConstant(3e-4);
      ASSERT_TRUE(f.initialize(s, again));
      heading_aligned = true;
    }
    PositionVelocityObs pv;
    pv.t_gps_ns = t;
    pv.lat_rad = e.lat_deg * kDeg_rad;
    pv.lon_rad = e.lon_deg * kDeg_rad;
    pv.height_m = e.h_ellipsoid_m;
    // Receiver sigmas floored: the reported cm are optimistic against IMU/GNSS timing and lever arm.
    pv.cov_position_ned_m2 =
        Eigen::Vector3d(std::max(e.sdn, 0.05), std::max(e.sde, 0.05), std::max(e.sdu, 0.1))
            .array()
            .square()
            .matrix()
            .asDiagonal();
    pv.has_velocity = true;
    pv.v_ned_mps = e.v_ned;
    pv.cov_velocity_ned_m2ps2 =
        Eigen::Vector3d(std::max(e.sdvn, 0.05), std::max(e.sdve, 0.05), std::max(e.sdvu, 0.1))
            .array()
            .square()
            .matrix()
            .asDiagonal();
    const UpdateOutcome o = f.update_position_velocity(pv);
    if (o.fused && heading_aligned) {
      rms_sum += o.nis;
      ++rms_n;
    }
    if (speed < 0.2) f.update_zero_velocity(t, 0.02);
  }
  ASSERT_EQ(drift_m.size(), 10u);
  std::vector<double> sorted = drift_m;
  std::sort(sorted.begin(), sorted.end());
  const double median = 0.5 * (sorted[4] + sorted[5]);
  double mean = 0.0;
  for (double d : drift_m) mean += d / drift_m.size();
  const SourceCounters& pvc = f.counters(Source::position_velocity);
  std::printf(
      "outage-end horizontal error: median %.2f m, mean %.2f m, max %.2f m; PV fused %llu, rejected %llu, "
      "mean NIS/row %.2f\n",
      median, mean, sorted.back(), static_cast<unsigned long long>(pvc.fused),
      static_cast<unsigned long long>(pvc.rejected_total()), pvc.mean_nis_per_row());
  // With the non-holonomic constraint (sigma 0.1 m/s) the median is 2.19 m (6.88 m without it,
  // COOPNAV_DRIVE_NHC_SIGMA=0); the bound is that figure plus margin, under the 3 m.
  if (nhc_sigma_mps == 0.1) {
    EXPECT_LT(median, 2.6);
  }
  EXPECT_LT(pvc.mean_nis_per_row(), 2.0);
  EXPECT_TRUE(is_finite(f.state()));
}

}  // namespace
}  // namespace coopnav::estimator
