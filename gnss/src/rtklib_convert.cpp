#include "rtklib_convert.hpp"

#include <algorithm>

namespace coopnav::gnss::rtk {

bool to_obsd(const SatelliteObservation& in, GpsTimeNs t_gps_ns, std::uint8_t receiver, obsd_t* out) {
  const int sat = to_rtklib_sat(in.satellite);
  if (sat <= 0 || sat > MAXSAT) return false;
  *out = obsd_t{};
  out->time = to_gtime(t_gps_ns);
  out->sat = static_cast<std::uint8_t>(sat);
  out->rcv = receiver;
  for (int i = 0; i < kSignalSlots; ++i) {
    const SignalObservation& s = in.signals[static_cast<std::size_t>(i)];
    out->code[i] = s.rtklib_code;
    out->P[i] = s.pseudorange_m;
    out->L[i] = s.carrier_phase_cycles;
    out->D[i] = s.doppler_hz;
    out->SNR[i] = s.cn0_millidbhz;
    out->LLI[i] = s.loss_of_lock;
  }
  return true;
}

bool from_obsd(const obsd_t& in, SatelliteObservation* out) {
  SatelliteObservation result;
  if (!from_rtklib_sat(in.sat, &result.satellite)) return false;
  for (int i = 0; i < kSignalSlots; ++i) {
    SignalObservation& s = result.signals[static_cast<std::size_t>(i)];
    s.rtklib_code = in.code[i];
    s.pseudorange_m = in.P[i];
    s.carrier_phase_cycles = in.L[i];
    s.doppler_hz = in.D[i];
    s.cn0_millidbhz = in.SNR[i];
    s.loss_of_lock = in.LLI[i];
  }
  *out = result;
  return true;
}

int to_obsd_epoch(const ObservationEpoch& in, obsd_t* out, int capacity) {
  int n = 0;
  for (const SatelliteObservation& sat : in.satellites) {
    if (n >= capacity) break;
    if (to_obsd(sat, in.t_gps_ns, in.receiver, out + n)) ++n;
  }
  return n;
}

void from_obsd_epoch(const obsd_t* in, int n, ObservationEpoch* out) {
  out->satellites.clear();
  if (n <= 0) return;
  out->t_gps_ns = from_gtime(in[0].time);
  out->receiver = in[0].rcv;
  out->satellites.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    SatelliteObservation sat;
    if (from_obsd(in[i], &sat)) out->satellites.push_back(sat);
  }
}

bool to_eph(const KeplerEphemeris& in, eph_t* out) {
  const int sat = to_rtklib_sat(in.satellite);
  if (sat <= 0) return false;
  eph_t e{};
  e.sat = sat;
  e.iode = in.iode;
  e.iodc = in.iodc;
  e.sva = in.accuracy_index;
  e.svh = in.health;
  e.week = in.week;
  e.code = in.code;
  e.flag = in.flag;
  e.toe = to_gtime(in.toe_gps_ns);
  e.toc = to_gtime(in.toc_gps_ns);
  e.ttr = to_gtime(in.transmission_gps_ns);
  e.A = in.semi_major_axis_m;
  e.e = in.eccentricity;
  e.i0 = in.inclination_rad;
  e.OMG0 = in.right_ascension_rad;
  e.omg = in.argument_of_perigee_rad;
  e.M0 = in.mean_anomaly_rad;
  e.deln = in.mean_motion_correction_radps;
  e.OMGd = in.right_ascension_rate_radps;
  e.idot = in.inclination_rate_radps;
  e.crc = in.crc_m;
  e.crs = in.crs_m;
  e.cuc = in.cuc_rad;
  e.cus = in.cus_rad;
  e.cic = in.cic_rad;
  e.cis = in.cis_rad;
  e.toes = in.toe_of_week_s;
  e.fit = in.fit_interval_h;
  e.f0 = in.clock_bias_s;
  e.f1 = in.clock_drift_sps;
  e.f2 = in.clock_drift_rate_sps2;
  std::copy(in.group_delay_s.begin(), in.group_delay_s.end(), e.tgd);
  e.Adot = in.semi_major_axis_rate_mps;
  e.ndot = in.mean_motion_rate_radps2;
  *out = e;
  return true;
}

bool from_eph(const eph_t& in, KeplerEphemeris* out) {
  KeplerEphemeris k;
  if (!from_rtklib_sat(in.sat, &k.satellite)) return false;
  k.iode = in.iode;
  k.iodc = in.iodc;
  k.accuracy_index = in.sva;
  k.health = in.svh;
  k.week = in.week;
  k.code = in.code;
  k.flag = in.flag;
  k.toe_gps_ns = from_gtime(in.toe);
  k.toc_gps_ns = from_gtime(in.toc);
  k.transmission_gps_ns = from_gtime(in.ttr);
  k.semi_major_axis_m = in.A;
  k.eccentricity = in.e;
  k.inclination_rad = in.i0;
  k.right_ascension_rad = in.OMG0;
  k.argument_of_perigee_rad = in.omg;
  k.mean_anomaly_rad = in.M0;
  k.mean_motion_correction_radps = in.deln;
  k.right_ascension_rate_radps = in.OMGd;
  k.inclination_rate_radps = in.idot;
  k.crc_m = in.crc;
  k.crs_m = in.crs;
  k.cuc_rad = in.cuc;
  k.cus_rad = in.cus;
  k.cic_rad = in.cic;
  k.cis_rad = in.cis;
  k.toe_of_week_s = in.toes;
  k.fit_interval_h = in.fit;
  k.clock_bias_s = in.f0;
  k.clock_drift_sps = in.f1;
  k.clock_drift_rate_sps2 = in.f2;
  std::copy(std::begin(in.tgd), std::end(in.tgd), k.group_delay_s.begin());
  k.semi_major_axis_rate_mps = in.Adot;
  k.mean_motion_rate_radps2 = in.ndot;
  *out = k;
  return true;
}

bool to_geph(const GlonassEphemeris& in, geph_t* out) {
  const int sat = to_rtklib_sat(in.satellite);
  if (sat <= 0 || in.satellite.system != Constellation::glonass) return false;
  geph_t g{};
  g.sat = sat;
  g.iode = in.iode;
  g.frq = in.frequency_channel;
  g.svh = in.health;
  g.sva = in.accuracy_index;
  g.age = in.age_days;
  g.toe = to_gtime(in.toe_gps_ns);
  g.tof = to_gtime(in.frame_time_gps_ns);
  for (int i = 0; i < 3; ++i) {
    g.pos[i] = in.r_ecef_m[static_cast<std::size_t>(i)];
    g.vel[i] = in.v_ecef_mps[static_cast<std::size_t>(i)];
    g.acc[i] = in.a_ecef_mps2[static_cast<std::size_t>(i)];
  }
  g.taun = in.clock_bias_s;
  g.gamn = in.relative_frequency_bias;
  g.dtaun = in.l1_l2_delay_s;
  *out = g;
  return true;
}

bool from_geph(const geph_t& in, GlonassEphemeris* out) {
  GlonassEphemeris g;
  if (!from_rtklib_sat(in.sat, &g.satellite) || g.satellite.system != Constellation::glonass) return false;
  g.iode = in.iode;
  g.frequency_channel = in.frq;
  g.health = in.svh;
  g.accuracy_index = in.sva;
  g.age_days = in.age;
  g.toe_gps_ns = from_gtime(in.toe);
  g.frame_time_gps_ns = from_gtime(in.tof);
  for (int i = 0; i < 3; ++i) {
    g.r_ecef_m[static_cast<std::size_t>(i)] = in.pos[i];
    g.v_ecef_mps[static_cast<std::size_t>(i)] = in.vel[i];
    g.a_ecef_mps2[static_cast<std::size_t>(i)] = in.acc[i];
  }
  g.clock_bias_s = in.taun;
  g.relative_frequency_bias = in.gamn;
  g.l1_l2_delay_s = in.dtaun;
  *out = g;
  return true;
}

}  // namespace coopnav::gnss::rtk
