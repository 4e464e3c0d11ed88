// Code observables on simulated epochs (nominal GPS + Galileo constellation, L1 + L2 / E1 +
// E5b, the broadcast Klobuchar model set on the navigation data): the corrected pseudoranges
// against the geometry the simulator used, the Doppler range rate against the change of the
// pseudorange, and each reason a satellite is refused.
#include "coopnav/gnss/code_observables.hpp"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <variant>
#include <vector>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "rtklib_abi.hpp"

namespace coopnav::gnss {
namespace {

const Eigen::Vector3d kReceiver_ecef_m(4157177.0658, 671230.4766, 4774767.0311);  // Stuttgart
const GpsTimeNs kT0 = gps_time_from_week_tow(2244, 43200.0);                      // 12:00 GPST
// Observations a minute after the constellation's first ephemerides (a Galileo record is not
// used before its reference time).
const GpsTimeNs kEpoch = kT0 + 60 * kNsPerSecond;

NavigationData nav_with_klobuchar() {
  NavigationData nav = make_nominal_constellation(kT0, 4.0);
  IonosphereUtc p;
  p.constellation = Constellation::gps;
  // A broadcast set of a solar-active day (alpha in s, s/sc, ...; beta in s, s/sc, ...).
  p.ionosphere = {1.118e-8, 2.235e-8, -5.960e-8, -1.192e-7, 9.011e4, 1.638e5, -1.311e5, -4.588e5};
  EXPECT_TRUE(nav.set_ionosphere_utc(p));
  return nav;
}

ObservableSimOptions quiet_options(bool second_frequency) {
  ObservableSimOptions o;
  o.second_frequency = second_frequency;
  o.code_noise_zenith_m = 0.05;
  o.multipath_code_m = 0.05;
  o.orbit_clock_error_m = 0.0;
  o.atmosphere_residual_m = 0.0;
  return o;
}

// Residuals against the simulated geometry (Sagnac, satellite clock, RTKLIB's troposphere),
// less their median: what remains is the receiver-independent error of the correction.
std::vector<double> residuals_above(const std::vector<CodeObservable>& obs, double min_elevation_deg) {
  double pos[3];
  ecef2pos(kReceiver_ecef_m.data(), pos);
  std::vector<double> r;
  for (const CodeObservable& o : obs) {
    const Eigen::Vector3d d = o.r_sat_ecef_m - kReceiver_ecef_m;
    const Eigen::Vector3d e = d.normalized();
    double azel[2];
    satazel(pos, e.data(), azel);
    if (azel[1] < min_elevation_deg * core::kDeg_rad) continue;
    const double sagnac_m =
        core::earth::kRotationRate_radps / core::earth::kSpeedOfLight_mps *
        (o.r_sat_ecef_m.x() * kReceiver_ecef_m.y() - o.r_sat_ecef_m.y() * kReceiver_ecef_m.x());
    gtime_t t{};
    r.push_back(o.pseudorange_m - d.norm() - sagnac_m + o.sat_clock_bias_m - tropmodel(t, pos, azel, 0.7));
  }
  std::vector<double> sorted = r;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  for (double& v : r) v -= median;
  return r;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST(CodeObservables, IonosphereFreeAndBroadcastModelRemoveTheIonosphere) {
  const NavigationData nav = nav_with_klobuchar();
  ObservableSimulator dual(nav, quiet_options(true)), single(nav, quiet_options(false));
  const int rx_dual = dual.add_receiver(7), rx_single = single.add_receiver(7);
  const ObservationEpoch e2 = dual.observe(rx_dual, kEpoch, kReceiver_ecef_m, Eigen::Vector3d::Zero());
  const ObservationEpoch e1 = single.observe(rx_single, kEpoch, kReceiver_ecef_m, Eigen::Vector3d::Zero());

  CodeObservableOptions o;
  o.galileo = true;  // one clock: the simulator gives both constellations the same receiver clock
  CodeObservableRejects rejects;
  const auto iono_free = code_observables(e2, nav, kReceiver_ecef_m, o, rejects);
  const auto modelled = code_observables(e1, nav, kReceiver_ecef_m, o, rejects);
  const auto uncorrected =
      code_observables(e1, nav, Eigen::Vector3d::Zero(), o, rejects);  // no position: no model
  EXPECT_EQ(rejects.total(), 0u);
  ASSERT_GE(iono_free.size(), 8u);
  ASSERT_EQ(modelled.size(), iono_free.size());
  for (const auto& c : iono_free) EXPECT_EQ(c.ionosphere, IonosphereCorrection::ionosphere_free);
  for (const auto& c : modelled) {
    EXPECT_EQ(c.ionosphere, IonosphereCorrection::broadcast_model);
    EXPECT_GT(c.ionosphere_delay_m, 0.5);  // daytime, mid-latitude
  }
  for (const auto& c : uncorrected) EXPECT_EQ(c.ionosphere, IonosphereCorrection::none);

  const double spread_iono_free = max_abs(residuals_above(iono_free, 15.0));
  const double spread_modelled = max_abs(residuals_above(modelled, 15.0));
  const double spread_uncorrected = max_abs(residuals_above(uncorrected, 15.0));
  std::printf(
      "largest residual about the common clock: ionosphere-free %.3f m, broadcast model %.3f m, uncorrected "
      "%.3f m\n",
      spread_iono_free, spread_modelled, spread_uncorrected);
  EXPECT_LT(spread_iono_free, 1.5);  // 0.05 m / sin(el) noise and multipath, ~3x through the combination
  EXPECT_LT(spread_modelled, 0.5);
  EXPECT_GT(spread_uncorrected, 2.0 * spread_modelled + 0.5);
}

TEST(CodeObservables, DopplerRangeRateFollowsThePseudorange) {
  const NavigationData nav = nav_with_klobuchar();
  ObservableSimOptions o = quiet_options(false);
  o.code_noise_zenith_m = 0.01;  // the pseudorange change over 1 s, to a few cm/s
  o.multipath_code_m = 0.01;
  ObservableSimulator sim(nav, o);
  const int rx = sim.add_receiver(3);
  const Eigen::Vector3d v_ecef_mps(0.0, 10.0, 0.0);  // 10 m/s, roughly east
  CodeObservableRejects rejects;
  const auto a = code_observables(sim.observe(rx, kEpoch, kReceiver_ecef_m, v_ecef_mps), nav,
                                  kReceiver_ecef_m, {}, rejects);
  const auto b =
      code_observables(sim.observe(rx, kEpoch + kNsPerSecond, kReceiver_ecef_m + v_ecef_mps, v_ecef_mps), nav,
                       kReceiver_ecef_m + v_ecef_mps, {}, rejects);
  int compared = 0;
  for (const auto& x : a)
    for (const auto& y : b) {
      if (!(x.satellite == y.satellite)) continue;
      ASSERT_TRUE(x.has_doppler && y.has_doppler);
      const double mean_rate = 0.5 * (x.range_rate_mps + y.range_rate_mps);
      // The change over 1 s against the mean of the end points' Doppler: the range acceleration's
      // curvature, the noise and the ionosphere's change stay within 0.2 m/s.
      EXPECT_NEAR(y.pseudorange_m + y.ionosphere_delay_m - x.pseudorange_m - x.ionosphere_delay_m, mean_rate,
                  0.2)
          << to_string(x.satellite);
      ++compared;
    }
  EXPECT_GE(compared, 6);
}

TEST(CodeObservables, RefusedSatellitesAreCountedByReason) {
  const NavigationData nav = nav_with_klobuchar();
  ObservableSimulator sim(nav, quiet_options(false));
  const int rx = sim.add_receiver(5);
  ObservationEpoch e = sim.observe(rx, kEpoch, kReceiver_ecef_m, Eigen::Vector3d::Zero());
  std::size_t gps = 0, galileo = 0;
  for (const auto& s : e.satellites) (s.satellite.system == Constellation::gps ? gps : galileo) += 1;
  ASSERT_GE(gps, 5u);
  ASSERT_GE(galileo, 1u);
  // One GPS satellite too weak, one with a non-finite pseudorange, one without an ephemeris (PRN 31
  // is not in the nominal constellation of 24), and a copy of an existing one renumbered.
  std::vector<SatelliteObservation*> gps_sats;
  for (auto& s : e.satellites)
    if (s.satellite.system == Constellation::gps) gps_sats.push_back(&s);
  gps_sats[0]->signals[0].cn0_millidbhz = 20000;
  gps_sats[1]->signals[0].pseudorange_m = std::nan("");
  SatelliteObservation unknown = *gps_sats[2];
  unknown.satellite.prn = 31;
  e.satellites.push_back(unknown);

  CodeObservableRejects rejects;
  const auto out = code_observables(e, nav, kReceiver_ecef_m, {}, rejects);  // GPS only
  EXPECT_EQ(rejects.constellation_not_used, galileo);
  EXPECT_EQ(rejects.no_usable_signal, 2u);
  EXPECT_EQ(rejects.no_ephemeris, 1u);
  EXPECT_EQ(out.size(), gps - 2);
  for (const auto& c : out) EXPECT_TRUE(std::isfinite(c.pseudorange_m) && c.r_sat_ecef_m.allFinite());
}

// The broadcast record's group delay and health: the same epoch against navigation data in which
// one GPS satellite carries a TGD of 10 ns and another is flagged unhealthy.
TEST(CodeObservables, GroupDelayOnOneBandAndUnhealthySatellites) {
  const NavigationData nav = nav_with_klobuchar();
  ObservableSimulator single(nav, quiet_options(false)), dual(nav, quiet_options(true));
  const ObservationEpoch e1 =
      single.observe(single.add_receiver(9), kEpoch, kReceiver_ecef_m, Eigen::Vector3d::Zero());
  const ObservationEpoch e2 =
      dual.observe(dual.add_receiver(9), kEpoch, kReceiver_ecef_m, Eigen::Vector3d::Zero());
  CodeObservableRejects rejects;
  const auto plain = code_observables(e1, nav, kReceiver_ecef_m, {}, rejects);
  ASSERT_GE(plain.size(), 3u);
  const SatelliteId delayed = plain[0].satellite, sick = plain[1].satellite;

  NavigationData changed = nav_with_klobuchar();
  for (Ephemeris e : nav.ephemerides()) {
    auto* k = std::get_if<KeplerEphemeris>(&e);
    if (k == nullptr) continue;
    if (k->satellite == delayed) k->group_delay_s[0] = 10e-9;
    if (k->satellite == sick) k->health = 1;
    changed.add(e);
  }
  CodeObservableRejects r1, r2;
  const auto with_tgd = code_observables(e1, changed, kReceiver_ecef_m, {}, r1);
  EXPECT_EQ(r1.unhealthy, 1u);
  EXPECT_EQ(with_tgd.size(), plain.size() - 1);
  bool seen = false;
  for (const auto& c : with_tgd) {
    EXPECT_FALSE(c.satellite == sick);
    if (!(c.satellite == delayed)) continue;
    seen = true;
    EXPECT_NEAR(plain[0].pseudorange_m - c.pseudorange_m, core::earth::kSpeedOfLight_mps * 10e-9,
                1e-6);  // L1: TGD
  }
  EXPECT_TRUE(seen);
  // The ionosphere-free combination is what the broadcast clock refers to: no TGD there.
  const auto iono_free_plain = code_observables(e2, nav, kReceiver_ecef_m, {}, rejects);
  const auto iono_free_tgd = code_observables(e2, changed, kReceiver_ecef_m, {}, r2);
  for (const auto& a : iono_free_plain) {
    for (const auto& b : iono_free_tgd) {
      if (a.satellite == b.satellite && a.satellite == delayed) {
        EXPECT_DOUBLE_EQ(a.pseudorange_m, b.pseudorange_m);
      }
    }
  }
}

TEST(CodeObservables, SignalFrequencies) {
  EXPECT_DOUBLE_EQ(signal_frequency_hz(Constellation::gps, CODE_L1C), FREQ1);
  EXPECT_DOUBLE_EQ(signal_frequency_hz(Constellation::gps, CODE_L2W), FREQ2);
  EXPECT_DOUBLE_EQ(signal_frequency_hz(Constellation::galileo, CODE_L7Q), FREQ7);
  EXPECT_EQ(signal_frequency_hz(Constellation::gps, 0), 0.0);
  EXPECT_EQ(signal_frequency_hz(Constellation::glonass, CODE_L1C), 0.0);
}

}  // namespace
}  // namespace coopnav::gnss

namespace coopnav::gnss {
namespace {

// time_str (rtklib_callbacks.cpp) replaces RTKLIB's with one that formats each (time, digits)
// once: it must give RTKLIB's own text whatever the order of the calls.
TEST(RtklibTimeText, SameTextAsTime2strInAnyOrder) {
  const gtime_t a = epoch2time(std::array<double, 6>{2025, 8, 28, 17, 30, 39.75}.data());
  gtime_t b = a;
  b.sec = 0.9999999;  // rounds up into the next second at 3 digits
  const gtime_t c = timeadd(a, 86400.0 * 400 + 0.123456789);
  char expected[64];
  for (int round = 0; round < 2; ++round) {
    for (const gtime_t& t : {a, b, c, a, a, c}) {
      for (int n : {0, 3, 9, 3}) {
        time2str(t, expected, n);
        EXPECT_STREQ(time_str(t, n), expected);
      }
    }
  }
  // The definition in use is coopnav's (the one RTKLIB's own calls reach too, before the library's).
  Dl_info where{};
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&time_str), &where), 0);
  EXPECT_NE(std::string(where.dli_fname).find("coopnav_gnss"), std::string::npos) << where.dli_fname;
  EXPECT_STREQ(time_str(b, 3), "2025/08/28 17:30:40.000");
  EXPECT_STREQ(time_str(a, 0), "2025/08/28 17:30:40");
  EXPECT_STREQ(time_str(a, 2), "2025/08/28 17:30:39.75");
}

}  // namespace
}  // namespace coopnav::gnss
