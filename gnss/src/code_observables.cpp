#include "coopnav/gnss/code_observables.hpp"

#include <cmath>
#include <optional>

#include "coopnav/core/earth.hpp"
#include "navigation_data_impl.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

bool used(Constellation c, const CodeObservableOptions& o) {
  switch (c) {
    case Constellation::gps:
      return o.gps;
    case Constellation::galileo:
      return o.galileo;
    case Constellation::beidou:
      return o.beidou;
    case Constellation::qzss:
      return o.qzss;
    default:
      return false;  // GLONASS (FDMA, one clock per channel), SBAS, IRNSS: not for the filter
  }
}

struct Band {
  double frequency_hz = 0.0;
  double pseudorange_m = 0.0;
  double cn0_dbhz = 0.0;
  float doppler_hz = 0.0f;
};

bool usable(const SignalObservation& s, double min_cn0_dbhz) {
  // 1e7 m: below any satellite's range, so 0 and junk are both refused. A C/N0 of 0 is "not
  // reported" (RINEX files without S observations): the mask cannot apply to it.
  return !s.empty() && std::isfinite(s.pseudorange_m) && s.pseudorange_m > 1e7 && s.pseudorange_m < 1e8 &&
         (s.cn0_millidbhz == 0 || s.cn0_dbhz() >= min_cn0_dbhz);
}

// A satellite's broadcast record nearest in reference time to t, for its group delay (GPS and
// QZSS only, where RTKLIB's selection is the nearest toe too). nullptr when there is none.
const eph_t* broadcast_record(const nav_t& nav, int sat, gtime_t t) {
  const eph_t* best = nullptr;
  for (int i = 0; i < nav.n; ++i) {
    if (nav.eph[i].sat != sat) continue;
    if (best == nullptr || std::abs(timediff(nav.eph[i].toe, t)) < std::abs(timediff(best->toe, t)))
      best = &nav.eph[i];
  }
  return best;
}

bool has_klobuchar(const nav_t& nav) {
  double sum = 0.0;
  for (double v : nav.ion_gps) sum += std::abs(v);
  // RTKLIB's ionmodel substitutes its 2004 defaults for a zero set: that is no model.
  return std::isfinite(sum) && sum > 0.0;
}

}  // namespace

double signal_frequency_hz(Constellation system, std::uint8_t rtklib_code) {
  if (rtklib_code == 0) return 0.0;
  const int sys = rtk::to_rtklib_system(system);
  if (sys == SYS_GLO || sys == SYS_NONE) return 0.0;  // FDMA: the channel number is needed
  return code2freq(sys, rtklib_code, 0);
}

std::vector<CodeObservable> code_observables(const ObservationEpoch& epoch, const NavigationData& nav,
                                             const Eigen::Vector3d& r_rx_ecef_m,
                                             const CodeObservableOptions& options,
                                             CodeObservableRejects& rejects) {
  std::vector<CodeObservable> out;
  out.reserve(epoch.satellites.size());
  const nav_t& rn = nav.impl().nav;
  const bool klobuchar = has_klobuchar(rn) && r_rx_ecef_m.allFinite() && r_rx_ecef_m.norm() > 6.0e6;
  double pos[3] = {0, 0, 0};
  if (klobuchar) ecef2pos(r_rx_ecef_m.data(), pos);
  const gtime_t t_rx = rtk::to_gtime(epoch.t_gps_ns);

  for (const SatelliteObservation& s : epoch.satellites) {
    if (!used(s.satellite.system, options)) {
      ++rejects.constellation_not_used;
      continue;
    }
    // The first two bands, in slot order, with a usable pseudorange and distinct frequencies.
    Band band[2];
    int n = 0;
    for (const SignalObservation& sig : s.signals) {
      if (n == 2) break;
      if (!usable(sig, options.min_cn0_dbhz)) continue;
      const double f = signal_frequency_hz(s.satellite.system, sig.rtklib_code);
      if (!(f > 0.0) || (n == 1 && f == band[0].frequency_hz)) continue;
      band[n++] = {f, sig.pseudorange_m, sig.cn0_dbhz(), sig.doppler_hz};
    }
    if (n == 0) {
      ++rejects.no_usable_signal;
      continue;
    }
    CodeObservable o;
    o.satellite = s.satellite;
    o.frequency_hz = band[0].frequency_hz;
    o.cn0_dbhz = band[0].cn0_dbhz;
    if (n == 2 && options.combine_two_bands) {
      const double f1s = band[0].frequency_hz * band[0].frequency_hz,
                   f2s = band[1].frequency_hz * band[1].frequency_hz;
      o.pseudorange_m = (f1s * band[0].pseudorange_m - f2s * band[1].pseudorange_m) / (f1s - f2s);
      o.ionosphere = IonosphereCorrection::ionosphere_free;
    } else {
      o.pseudorange_m = band[0].pseudorange_m;
    }
    // Transmission time from the pseudorange, then corrected by the satellite clock (as
    // RTKLIB's satposs): no receiver position needed, and the error is far below a metre.
    GpsTimeNs t_tx =
        epoch.t_gps_ns -
        static_cast<GpsTimeNs>(std::llround(o.pseudorange_m / core::earth::kSpeedOfLight_mps * 1e9));
    std::optional<SatelliteState> st = nav.satellite_state(s.satellite, t_tx);
    if (st) {
      t_tx -= static_cast<GpsTimeNs>(std::llround(st->clock_bias_s * 1e9));
      st = nav.satellite_state(s.satellite, t_tx);
    }
    if (!st || !st->r_ecef_m.allFinite()) {
      ++rejects.no_ephemeris;
      continue;
    }
    // The health of the record the state came from; QZSS's L6 bit does not concern the code
    // (as RTKLIB's satexclude masks it).
    const int health = s.satellite.system == Constellation::qzss ? (st->health & 0xFE) : st->health;
    if (health != 0) {
      ++rejects.unhealthy;
      continue;
    }
    const eph_t* record = broadcast_record(rn, rtk::to_rtklib_sat(s.satellite), t_rx);
    // One GPS / QZSS band: the broadcast clock refers to the L1/L2 ionosphere-free combination,
    // so L1 carries the group delay TGD and L2 gamma * TGD (IS-GPS-200 20.3.3.3.3.2). L5 (ISC,
    // CNAV only) and other constellations' single bands are left as they are.
    if (o.ionosphere != IonosphereCorrection::ionosphere_free && record != nullptr &&
        (s.satellite.system == Constellation::gps || s.satellite.system == Constellation::qzss)) {
      const double tgd_m = core::earth::kSpeedOfLight_mps * record->tgd[0];
      if (o.frequency_hz == FREQ1)
        o.pseudorange_m -= tgd_m;
      else if (o.frequency_hz == FREQ2)
        o.pseudorange_m -= (FREQ1 / FREQ2) * (FREQ1 / FREQ2) * tgd_m;
    }
    o.r_sat_ecef_m = st->r_ecef_m;
    o.v_sat_ecef_mps = st->v_ecef_mps;
    o.sat_clock_bias_m = core::earth::kSpeedOfLight_mps * st->clock_bias_s;
    o.sat_clock_drift_mps = core::earth::kSpeedOfLight_mps * st->clock_drift_sps;
    o.ephemeris_variance_m2 = st->variance_m2;
    if (o.ionosphere == IonosphereCorrection::none && klobuchar) {
      const Eigen::Vector3d los = (o.r_sat_ecef_m - r_rx_ecef_m).normalized();
      double azel[2] = {0, 0};
      satazel(pos, los.data(), azel);
      const double l1_delay_m = ionmodel(t_rx, rn.ion_gps, pos, azel);
      const double scale = (FREQ1 / o.frequency_hz) * (FREQ1 / o.frequency_hz);
      o.ionosphere_delay_m = l1_delay_m * scale;
      o.pseudorange_m -= o.ionosphere_delay_m;
      o.ionosphere = IonosphereCorrection::broadcast_model;
    }
    o.has_doppler = band[0].doppler_hz != 0.0f && std::isfinite(band[0].doppler_hz);
    if (o.has_doppler)
      o.range_rate_mps =
          -core::earth::kSpeedOfLight_mps / o.frequency_hz * static_cast<double>(band[0].doppler_hz);
    out.push_back(o);
  }
  return out;
}

}  // namespace coopnav::gnss
