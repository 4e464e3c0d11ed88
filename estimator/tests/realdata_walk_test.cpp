// Real data: ublox_icm_walk (handheld walk, ICM-45686 MEMS IMU at ~152 Hz, raw u-blox UBX at
// 4 Hz). Tight coupling: the recording's own RXM-RAWX pseudoranges and Dopplers, with broadcast
// ephemerides from its RXM-SFRBX, both decoded by the gnss library's UBX reader, go through the
// filter's pseudorange update. The position (antenna) is scored against the receiver's RTK
// solution (NAV-PVT, cm when fixed), which the filter never sees. Frames and time bases follow the
// data's README.txt.
//
// Pseudoranges: dual-frequency ionosphere-free (GPS L1C/A + L2C or L5, Galileo E1 + E5a), so no
// ionosphere model is needed. The filter has one receiver clock; the Galileo-GPS inter-system bias
// is measured from the first static seconds against a single-point (SPP) fix and applied as a
// constant. The start position comes from that SPP fix, not from the RTK reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/alignment.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/gnss/code_observables.hpp"
#include "coopnav/gnss/receiver.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/testing/data.hpp"
#include "realdata_imu.hpp"

namespace coopnav::estimator {
namespace {

using core::kDeg_rad;
using core::earth::kSpeedOfLight_mps;
constexpr int kGpsWeek = 2381;
constexpr double kStaticStartTow_s = 408641.5;  // README: IMU log starts at 408640.96; still until ~408652
constexpr double kStaticEndTow_s = 408651.0;

std::int64_t to_ns(double tow_s) { return testing_data::gps_ns(kGpsWeek, tow_s); }

struct RtkEpoch {
  double tow_s;
  double lat_deg, lon_deg, h_ellipsoid_m;
  int carr_soln;  // 2 fixed, 1 float
};

// gnss_1730_navpvt.csv: iTOW_s, ..., carrSoln (col 11), ..., lon_deg (13), lat_deg (14), height_ell_m (15).
std::vector<RtkEpoch> read_navpvt(const std::string& path) {
  std::ifstream in(path);
  std::vector<RtkEpoch> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == 'i') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    if (f.size() < 16) continue;
    out.push_back({std::stod(f[0]), std::stod(f[14]), std::stod(f[13]), std::stod(f[15]), std::stoi(f[11])});
  }
  return out;
}

std::vector<ImuSample> read_imu(const std::string& path, const Eigen::Matrix3d& C_bs) {
  return testing_data::read_imu_csv(path, C_bs, kGpsWeek, 0.0);  // README: imu_t_off = 0 s for this set
}

struct EpochObs {
  std::int64_t t_gps_ns = 0;
  std::vector<PseudorangeObs> obs;
  std::vector<bool> galileo;
};

// The gnss library's code observables (dual-frequency ionosphere-free, GPS + Galileo, first two
// bands above 25 dB-Hz) as the filter's pseudoranges, as the estimator service forms them.
EpochObs build_observations(const gnss::ObservationEpoch& e, const gnss::NavigationData& nav) {
  EpochObs out;
  out.t_gps_ns = e.t_gps_ns;
  gnss::CodeObservableOptions options;
  options.galileo = true;  // the inter-system bias is measured and applied below
  gnss::CodeObservableRejects rejects;
  for (const gnss::CodeObservable& c :
       gnss::code_observables(e, nav, Eigen::Vector3d::Zero(), options, rejects)) {
    if (c.ionosphere != gnss::IonosphereCorrection::ionosphere_free)
      continue;  // no broadcast model in this log
    PseudorangeObs o;
    o.sat_id = static_cast<int>(c.satellite.system) * 100 + c.satellite.prn;
    o.r_sat_ecef_m = c.r_sat_ecef_m;
    o.sat_clock_bias_m = c.sat_clock_bias_m;
    o.pseudorange_m = c.pseudorange_m;
    o.has_doppler = c.has_doppler;
    o.range_rate_mps = c.range_rate_mps;
    o.v_sat_ecef_mps = c.v_sat_ecef_mps;
    o.sat_clock_drift_mps = c.sat_clock_drift_mps;
    o.range_rate_sigma_mps = 0.1;
    out.obs.push_back(o);
    out.galileo.push_back(c.satellite.system == gnss::Constellation::galileo);
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(RealDataWalk, TightCouplingPseudorangesAgainstRtk) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "imu_gnss/ublox_icm_walk");
  COOPNAV_REQUIRE_DATA(dir, "imu_gnss/ublox_icm_walk");

  gnss::ReceiverDecoder decoder(gnss::ReceiverFormat::ubx);
  std::vector<gnss::ObservationEpoch> epochs;
  decoder.on_epoch([&](const gnss::ObservationEpoch& e) { epochs.push_back(e); });
  decoder.decode_file((*dir / "gnss_1730.ubx").string());
  const gnss::NavigationData& nav = decoder.navigation();
  int eph_gps = 0, eph_gal = 0, eph_bds = 0;
  for (const gnss::Ephemeris& eph : nav.ephemerides()) {
    const gnss::SatelliteId id = std::visit([](const auto& k) { return k.satellite; }, eph);
    eph_gps += id.system == gnss::Constellation::gps;
    eph_gal += id.system == gnss::Constellation::galileo;
    eph_bds += id.system == gnss::Constellation::beidou;
  }
  std::printf("UBX: %zu epochs, %llu ephemerides (GPS %d, Galileo %d, BeiDou %d), %llu decode errors\n",
              epochs.size(), static_cast<unsigned long long>(decoder.counters().ephemerides), eph_gps,
              eph_gal, eph_bds, static_cast<unsigned long long>(decoder.counters().decode_errors));
  ASSERT_GT(epochs.size(), 500u);

  // README: f_b = C f_s with C = Euler_to_CTM(rpy = [180, 0, -90] deg), the transpose of C_b^n.
  const Eigen::Matrix3d C_bs =
      q_nb_from_euler_321(-90.0 * kDeg_rad, 0.0, 180.0 * kDeg_rad).toRotationMatrix().transpose();
  const std::vector<ImuSample> imu = read_imu((*dir / "imu_1730_gpst.csv").string(), C_bs);
  const std::vector<RtkEpoch> rtk = read_navpvt((*dir / "gnss_1730_navpvt.csv").string());
  ASSERT_GT(imu.size(), 15000u);
  ASSERT_GT(rtk.size(), 500u);

  FilterConfig cfg;
  cfg.imu.velocity_random_walk_mps_per_sqrt_s = 2.0e-3;
  cfg.imu.angular_random_walk_rad_per_sqrt_s = 1.0e-3;
  cfg.imu.accel_bias_stability_mps2 = 0.01;
  cfg.imu.gyro_bias_stability_radps = 1e-4;
  cfg.accel_bias_tau_s = 300.0;
  cfg.gyro_bias_tau_s = 300.0;
  cfg.bias_estimates_decay = true;
  cfg.r_antenna_b_m = Eigen::Vector3d(0.0, -0.05, 0.0);
  cfg.use_cooperative = false;
  cfg.use_pseudoranges = true;
  cfg.use_magnetometer = false;
  // Ionosphere-free code amplifies the noise ~3x; walking multipath (README: std 0.9-2.0 m).
  cfg.pseudorange_sigma_zenith_m = 1.5;
  cfg.pseudorange_sigma_elevation_m = 1.0;
  cfg.elevation_mask_rad = 10.0 * kDeg_rad;

  // Static window: SPP fix, receiver clock (GPS) and Galileo-GPS inter-system bias from the
  // ionosphere-free residuals against that fix.
  std::vector<double> isb_m, clock_m, clock_t_s;
  int sats_static = 0;
  std::optional<gnss::SppFix> spp0;
  for (const gnss::ObservationEpoch& e : epochs) {
    const double tow = gnss::gps_tow_s(e.t_gps_ns);
    if (tow < kStaticStartTow_s || tow > kStaticEndTow_s) continue;
    const std::optional<gnss::SppFix> fix = gnss::solve_spp(e, nav);
    if (!fix) continue;
    if (!spp0) spp0 = fix;
    const EpochObs eo = build_observations(e, nav);
    std::vector<double> res_gps, res_gal;
    for (std::size_t i = 0; i < eo.obs.size(); ++i) {
      const PseudorangeObs& o = eo.obs[i];
      const Eigen::Vector3d d = o.r_sat_ecef_m - fix->r_ecef_m;
      const Eigen::Vector3d u_ned = core::C_en(fix->lat_rad, fix->lon_rad).transpose() * d.normalized();
      const double sin_el = -u_ned.z();
      if (sin_el < std::sin(cfg.elevation_mask_rad)) continue;
      const double sagnac = core::earth::kRotationRate_radps / kSpeedOfLight_mps *
                            (o.r_sat_ecef_m.x() * fix->r_ecef_m.y() - o.r_sat_ecef_m.y() * fix->r_ecef_m.x());
      const double r = o.pseudorange_m - d.norm() - sagnac + o.sat_clock_bias_m -
                       troposphere_delay_m(fix->lat_rad, fix->height_m, std::asin(sin_el));
      (eo.galileo[i] ? res_gal : res_gps).push_back(r);
    }
    if (res_gps.empty()) continue;
    clock_m.push_back(median(res_gps));
    clock_t_s.push_back(tow);
    if (!res_gal.empty()) isb_m.push_back(median(res_gal) - clock_m.back());
    sats_static += static_cast<int>(res_gps.size() + res_gal.size());
  }
  ASSERT_TRUE(spp0.has_value());
  ASSERT_GT(clock_m.size(), 10u);
  const double isb = median(isb_m);  // 0 without Galileo
  const double clock_drift0 = (clock_m.back() - clock_m.front()) / (clock_t_s.back() - clock_t_s.front());
  std::printf(
      "static window: %zu epochs, %.1f iono-free satellites per epoch, Galileo-GPS bias %.2f m (%zu epochs), "
      "clock %.1f m drifting %.3f m/s\n",
      clock_m.size(), static_cast<double>(sats_static) / clock_m.size(), isb, isb_m.size(), clock_m.back(),
      clock_drift0);

  std::vector<ImuSample> still;
  for (const ImuSample& s : imu)
    if (s.t_gps_ns >= to_ns(kStaticStartTow_s) && s.t_gps_ns < to_ns(kStaticEndTow_s)) still.push_back(s);
  const auto align = align_static(still, spp0->lat_rad, 0.0);
  ASSERT_TRUE(align.has_value());

  CooperativeFilter f(cfg);
  NavState x0;
  x0.t_gps_ns = still.back().t_gps_ns;
  x0.lat_rad = spp0->lat_rad;
  x0.lon_rad = spp0->lon_rad;
  x0.height_m = spp0->height_m;
  x0.q_nb = align->q_nb;
  x0.gyro_bias_b_radps = align->gyro_bias_b_radps;
  x0.clock_bias_m = clock_m.back();
  x0.clock_drift_mps = clock_drift0;
  InitialSigmas sig;
  sig.position_ned_m.setConstant(3.0);
  sig.velocity_ned_mps.setConstant(0.1);
  sig.attitude_rad = Eigen::Vector3d(0.02, 0.02, 3.0);  // heading unknown until walking
  sig.accel_bias_mps2.setConstant(0.05);
  sig.gyro_bias_radps.setConstant(0.002);
  sig.clock_bias_m = 5.0;
  sig.clock_drift_mps = 0.5;
  ASSERT_TRUE(f.initialize(x0, sig));

  bool heading_aligned = false;
  std::size_t i_imu = 0, i_rtk = 0;
  double sum_h2 = 0.0, sum_v2 = 0.0, sum_v = 0.0;
  int scored = 0;
  for (const gnss::ObservationEpoch& e : epochs) {
    const std::int64_t t = e.t_gps_ns;
    while (i_imu < imu.size() && imu[i_imu].t_gps_ns <= t) {
      if (imu[i_imu].t_gps_ns > f.state().t_gps_ns) f.propagate(imu[i_imu]);
      ++i_imu;
    }
    if (t <= x0.t_gps_ns) continue;
    EpochObs eo = build_observations(e, nav);
    for (std::size_t i = 0; i < eo.obs.size(); ++i)
      if (eo.galileo[i]) eo.obs[i].sat_clock_bias_m -= isb;  // predicted range carries the bias
    f.update_pseudoranges(t, eo.obs);

    const NavState& s = f.state();
    if (!heading_aligned && s.v_ned_mps.head<2>().norm() > 0.8) {
      // Walking heading: the filter's own course over ground (device carried facing forward).
      NavState again = s;
      const Eigen::Vector3d e321 = euler_321_rad(s.q_nb);
      again.q_nb = q_nb_from_euler_321(std::atan2(s.v_ned_mps.y(), s.v_ned_mps.x()), e321(1), e321(2));
      InitialSigmas sig2 = sig;
      sig2.position_ned_m.setConstant(2.0);
      sig2.velocity_ned_mps.setConstant(0.3);
      sig2.attitude_rad = Eigen::Vector3d(0.02, 0.02, 0.3);
      sig2.clock_bias_m = 2.0;
      sig2.clock_drift_mps = 0.2;
      ASSERT_TRUE(f.initialize(again, sig2));
      heading_aligned = true;
    }

    // Score the antenna position against the RTK epoch at the same time stamp.
    while (i_rtk < rtk.size() && to_ns(rtk[i_rtk].tow_s) < t - 5'000'000) ++i_rtk;
    if (i_rtk >= rtk.size() || std::llabs(to_ns(rtk[i_rtk].tow_s) - t) > 5'000'000) continue;
    const RtkEpoch& ref = rtk[i_rtk];
    const core::earth::Radii r = core::earth::radii_of_curvature(s.lat_rad);
    const Eigen::Vector3d lever_n = f.state().q_nb * cfg.r_antenna_b_m;
    const double dn = (ref.lat_deg * kDeg_rad - s.lat_rad) * (r.meridian_m + s.height_m) - lever_n.x();
    const double de =
        (ref.lon_deg * kDeg_rad - s.lon_rad) * (r.transverse_m + s.height_m) * std::cos(s.lat_rad) -
        lever_n.y();
    const double dd = -(ref.h_ellipsoid_m - s.height_m) - lever_n.z();
    sum_h2 += dn * dn + de * de;
    sum_v2 += dd * dd;
    sum_v += dd;
    ++scored;
  }
  const SourceCounters& prc = f.counters(Source::pseudorange);
  ASSERT_GT(scored, 400);
  EXPECT_GT(prc.fused, 450u);
  const double rms_h = std::sqrt(sum_h2 / scored), rms_v = std::sqrt(sum_v2 / scored);
  std::printf(
      "tight coupling vs RTK over %d epochs: horizontal RMS %.2f m, vertical RMS %.2f m (mean down error "
      "%.2f m); "
      "pseudorange updates fused %llu, rejected %llu, mean NIS/row %.2f\n",
      scored, rms_h, rms_v, sum_v / scored, static_cast<unsigned long long>(prc.fused),
      static_cast<unsigned long long>(prc.rejected_total()), prc.mean_nis_per_row());
  // GPS only (the UBX holds complete LNAV ephemerides of 4 GPS satellites and none for Galileo):
  // horizontal 7.86 m, vertical 4.12 m; bounds are those figures plus margin.
  EXPECT_LT(rms_h, 9.0);
  EXPECT_LT(rms_v, 5.0);
  EXPECT_LT(prc.mean_nis_per_row(), 2.0);
  EXPECT_TRUE(is_finite(f.state()));
}

}  // namespace
}  // namespace coopnav::estimator
