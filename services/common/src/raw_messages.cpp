#include "coopnav/services/raw_messages.hpp"

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <set>
#include <variant>

namespace coopnav::services {
namespace {

v1::Constellation to_v1(gnss::Constellation c) {
  switch (c) {
    case gnss::Constellation::gps:
      return v1::CONSTELLATION_GPS;
    case gnss::Constellation::glonass:
      return v1::CONSTELLATION_GLONASS;
    case gnss::Constellation::galileo:
      return v1::CONSTELLATION_GALILEO;
    case gnss::Constellation::beidou:
      return v1::CONSTELLATION_BEIDOU;
    case gnss::Constellation::qzss:
      return v1::CONSTELLATION_QZSS;
    case gnss::Constellation::sbas:
      return v1::CONSTELLATION_SBAS;
    case gnss::Constellation::irnss:
      return v1::CONSTELLATION_IRNSS;
  }
  return v1::CONSTELLATION_UNSPECIFIED;
}

std::optional<gnss::Constellation> from_v1(v1::Constellation c) {
  switch (c) {
    case v1::CONSTELLATION_GPS:
      return gnss::Constellation::gps;
    case v1::CONSTELLATION_GLONASS:
      return gnss::Constellation::glonass;
    case v1::CONSTELLATION_GALILEO:
      return gnss::Constellation::galileo;
    case v1::CONSTELLATION_BEIDOU:
      return gnss::Constellation::beidou;
    case v1::CONSTELLATION_QZSS:
      return gnss::Constellation::qzss;
    case v1::CONSTELLATION_SBAS:
      return gnss::Constellation::sbas;
    case v1::CONSTELLATION_IRNSS:
      return gnss::Constellation::irnss;
    default:
      return std::nullopt;
  }
}

constexpr int kMaxSatellitesPerEpoch = 128;

}  // namespace

std::string satellite_key(const gnss::SatelliteId& id) {
  static const char letters[] = {'G', 'R', 'E', 'C', 'J', 'S', 'I'};
  char buf[16];
  std::snprintf(buf, sizeof buf, "%c%02d", letters[static_cast<int>(id.system)], id.prn);
  return buf;
}

void to_message(const gnss::ObservationEpoch& e, v1::GnssRawEpoch& out) {
  out.mutable_header()->set_t_gps_ns(e.t_gps_ns);
  out.set_receiver_index(e.receiver);
  for (const auto& s : e.satellites) {
    auto* so = out.add_satellites();
    so->mutable_satellite()->set_constellation(to_v1(s.satellite.system));
    so->mutable_satellite()->set_prn(static_cast<std::uint32_t>(s.satellite.prn));
    for (int slot = 0; slot < gnss::kSignalSlots; ++slot) {
      const auto& sig = s.signals[static_cast<std::size_t>(slot)];
      if (sig.empty()) continue;
      auto* o = so->add_signals();
      o->set_rtklib_code(sig.rtklib_code);
      o->set_rinex_code(gnss::signal_code_name(sig.rtklib_code));
      o->set_frequency_slot(static_cast<std::uint32_t>(slot));
      o->set_pseudorange_m(sig.pseudorange_m);
      o->set_carrier_phase_cycles(sig.carrier_phase_cycles);
      o->set_doppler_hz(sig.doppler_hz);
      o->set_cn0_dbhz(sig.cn0_dbhz());
      o->set_loss_of_lock(sig.loss_of_lock);
      o->set_lock_time_s(sig.lock_time_s);
    }
  }
}

std::optional<gnss::ObservationEpoch> from_message(const v1::GnssRawEpoch& m, RawRejects& rejects,
                                                   std::string* why) {
  auto fail = [&](const char* what) -> std::optional<gnss::ObservationEpoch> {
    if (why) *why = what;
    return std::nullopt;
  };
  if (m.header().t_gps_ns() <= 0) return fail("no time tag");
  if (m.satellites_size() > kMaxSatellitesPerEpoch) return fail("more satellites than a receiver tracks");
  gnss::ObservationEpoch e;
  e.t_gps_ns = m.header().t_gps_ns();
  e.receiver = m.receiver_index() == 2 ? 2 : 1;
  std::set<std::pair<int, int>> seen;
  for (const auto& so : m.satellites()) {
    const auto system = from_v1(so.satellite().constellation());
    const int prn = static_cast<int>(so.satellite().prn());
    if (!system || prn <= 0 || prn > 200 || !seen.emplace(static_cast<int>(*system), prn).second) {
      ++rejects.satellites;
      continue;
    }
    gnss::SatelliteObservation s;
    s.satellite = {*system, prn};
    bool any = false;
    for (const auto& o : so.signals()) {
      if (o.frequency_slot() >= static_cast<std::uint32_t>(gnss::kSignalSlots) || o.rtklib_code() == 0 ||
          o.rtklib_code() > 255 || !s.signals[o.frequency_slot()].empty()) {
        ++rejects.signals;
        continue;
      }
      auto& sig = s.signals[o.frequency_slot()];
      sig.rtklib_code = static_cast<std::uint8_t>(o.rtklib_code());
      sig.pseudorange_m = o.pseudorange_m();
      sig.carrier_phase_cycles = o.carrier_phase_cycles();
      sig.doppler_hz = static_cast<float>(o.doppler_hz());
      const double cn0 = o.cn0_dbhz();
      sig.cn0_millidbhz = std::isfinite(cn0) && cn0 > 0.0 && cn0 < 65.0
                              ? static_cast<std::uint16_t>(std::lround(cn0 * 1000.0))
                              : 0;
      sig.loss_of_lock = static_cast<std::uint8_t>(o.loss_of_lock() & 0x3u);
      sig.lock_time_s = std::isfinite(o.lock_time_s()) ? o.lock_time_s() : 0.0;
      any = true;
    }
    if (any)
      e.satellites.push_back(s);
    else
      ++rejects.satellites;
  }
  return e;
}

void to_message(const gnss::KeplerEphemeris& k, v1::GnssEphemeris& out) {
  auto* o = out.mutable_kepler();
  o->mutable_satellite()->set_constellation(to_v1(k.satellite.system));
  o->mutable_satellite()->set_prn(static_cast<std::uint32_t>(k.satellite.prn));
  o->set_iode(k.iode);
  o->set_iodc(k.iodc);
  o->set_accuracy_index(k.accuracy_index);
  o->set_health(k.health);
  o->set_week(k.week);
  o->set_code(k.code);
  o->set_flag(k.flag);
  o->set_toe_gps_ns(k.toe_gps_ns);
  o->set_toc_gps_ns(k.toc_gps_ns);
  o->set_transmission_gps_ns(k.transmission_gps_ns);
  o->set_semi_major_axis_m(k.semi_major_axis_m);
  o->set_eccentricity(k.eccentricity);
  o->set_inclination_rad(k.inclination_rad);
  o->set_right_ascension_rad(k.right_ascension_rad);
  o->set_argument_of_perigee_rad(k.argument_of_perigee_rad);
  o->set_mean_anomaly_rad(k.mean_anomaly_rad);
  o->set_mean_motion_correction_radps(k.mean_motion_correction_radps);
  o->set_right_ascension_rate_radps(k.right_ascension_rate_radps);
  o->set_inclination_rate_radps(k.inclination_rate_radps);
  o->set_crc_m(k.crc_m);
  o->set_crs_m(k.crs_m);
  o->set_cuc_rad(k.cuc_rad);
  o->set_cus_rad(k.cus_rad);
  o->set_cic_rad(k.cic_rad);
  o->set_cis_rad(k.cis_rad);
  o->set_toe_of_week_s(k.toe_of_week_s);
  o->set_fit_interval_h(k.fit_interval_h);
  o->set_clock_bias_s(k.clock_bias_s);
  o->set_clock_drift_sps(k.clock_drift_sps);
  o->set_clock_drift_rate_sps2(k.clock_drift_rate_sps2);
  for (double g : k.group_delay_s) o->add_group_delay_s(g);
  o->set_semi_major_axis_rate_mps(k.semi_major_axis_rate_mps);
  o->set_mean_motion_rate_radps2(k.mean_motion_rate_radps2);
}

void to_message(const gnss::GlonassEphemeris& g, v1::GnssEphemeris& out) {
  auto* o = out.mutable_glonass();
  o->mutable_satellite()->set_constellation(to_v1(g.satellite.system));
  o->mutable_satellite()->set_prn(static_cast<std::uint32_t>(g.satellite.prn));
  o->set_iode(g.iode);
  o->set_frequency_channel(g.frequency_channel);
  o->set_health(g.health);
  o->set_accuracy_index(g.accuracy_index);
  o->set_age_days(g.age_days);
  o->set_toe_gps_ns(g.toe_gps_ns);
  o->set_frame_time_gps_ns(g.frame_time_gps_ns);
  auto set3 = [](v1::Vector3* v, const std::array<double, 3>& a) {
    v->set_x(a[0]);
    v->set_y(a[1]);
    v->set_z(a[2]);
  };
  set3(o->mutable_r_ecef_m(), g.r_ecef_m);
  set3(o->mutable_v_ecef_mps(), g.v_ecef_mps);
  set3(o->mutable_a_ecef_mps2(), g.a_ecef_mps2);
  o->set_clock_bias_s(g.clock_bias_s);
  o->set_relative_frequency_bias(g.relative_frequency_bias);
  o->set_l1_l2_delay_s(g.l1_l2_delay_s);
}

void to_message(const gnss::Ephemeris& e, v1::GnssEphemeris& out) {
  std::visit([&out](const auto& x) { to_message(x, out); }, e);
}

std::string ephemeris_key(const gnss::Ephemeris& e) {
  if (const auto* k = std::get_if<gnss::KeplerEphemeris>(&e)) {
    std::string key = satellite_key(k->satellite);
    // RINEX 3.03 Galileo data sources: bit 1 F/NAV E5a, bit 8 F/NAV; the rest I/NAV.
    if (k->satellite.system == gnss::Constellation::galileo) key += (k->code & 0x102) ? "/fnav" : "/inav";
    return key;
  }
  return satellite_key(std::get<gnss::GlonassEphemeris>(e).satellite);
}

void to_message(const gnss::IonosphereUtc& p, v1::GnssEphemeris& out) {
  auto* o = out.mutable_iono_utc();
  o->set_constellation(to_v1(p.constellation));
  const std::size_t n = gnss::ionosphere_parameter_count(p.constellation);
  for (std::size_t i = 0; i < n; ++i) o->add_ionosphere(p.ionosphere[i]);
  for (double v : p.utc) o->add_utc(v);
}

std::string ionosphere_utc_key(gnss::Constellation c) {
  switch (c) {
    case gnss::Constellation::gps:
      return "iono/GPS";
    case gnss::Constellation::galileo:
      return "iono/GAL";
    case gnss::Constellation::qzss:
      return "iono/QZS";
    case gnss::Constellation::beidou:
      return "iono/BDS";
    case gnss::Constellation::irnss:
      return "iono/IRN";
    case gnss::Constellation::glonass:
      return "iono/GLO";
    case gnss::Constellation::sbas:
      return "iono/SBS";
  }
  return "iono/?";
}

std::optional<gnss::IonosphereUtc> ionosphere_utc_from_message(const v1::GnssEphemeris& m, std::string* why) {
  auto fail = [&](const char* what) -> std::optional<gnss::IonosphereUtc> {
    if (why) *why = what;
    return std::nullopt;
  };
  if (!m.has_iono_utc()) return fail("not ionosphere/UTC parameters");
  const auto& o = m.iono_utc();
  const auto system = from_v1(o.constellation());
  if (!system || gnss::ionosphere_parameter_count(*system) == 0)
    return fail("constellation without ionosphere/UTC parameters");
  gnss::IonosphereUtc p;
  p.constellation = *system;
  if (static_cast<std::size_t>(o.ionosphere_size()) > gnss::ionosphere_parameter_count(*system) ||
      static_cast<std::size_t>(o.utc_size()) > p.utc.size())
    return fail("too many ionosphere/UTC values");
  for (int i = 0; i < o.ionosphere_size(); ++i) p.ionosphere[static_cast<std::size_t>(i)] = o.ionosphere(i);
  for (int i = 0; i < o.utc_size(); ++i) p.utc[static_cast<std::size_t>(i)] = o.utc(i);
  for (double v : p.ionosphere)
    if (!std::isfinite(v)) return fail("non-finite ionosphere parameter");
  for (double v : p.utc)
    if (!std::isfinite(v)) return fail("non-finite UTC parameter");
  if (!p.has_ionosphere() && !p.has_utc()) return fail("no ionosphere/UTC values");
  return p;
}

std::optional<gnss::Ephemeris> from_message(const v1::GnssEphemeris& m, std::string* why) {
  auto fail = [&](const char* what) -> std::optional<gnss::Ephemeris> {
    if (why) *why = what;
    return std::nullopt;
  };
  auto finite = [](std::initializer_list<double> values) {
    for (double v : values)
      if (!std::isfinite(v)) return false;
    return true;
  };
  if (!m.has_kepler() && !m.has_glonass()) return fail("not an orbit (ionosphere/UTC or empty)");
  const v1::SatelliteId& sat = m.has_kepler() ? m.kepler().satellite() : m.glonass().satellite();
  const auto system = from_v1(sat.constellation());
  const int prn = static_cast<int>(sat.prn());
  if (!system || prn <= 0 || prn > 200) return fail("unknown satellite");
  if (m.has_kepler()) {
    const auto& o = m.kepler();
    if (*system == gnss::Constellation::glonass) return fail("Keplerian orbit for a GLONASS satellite");
    if (!finite({o.semi_major_axis_m(),
                 o.eccentricity(),
                 o.inclination_rad(),
                 o.right_ascension_rad(),
                 o.argument_of_perigee_rad(),
                 o.mean_anomaly_rad(),
                 o.mean_motion_correction_radps(),
                 o.right_ascension_rate_radps(),
                 o.inclination_rate_radps(),
                 o.crc_m(),
                 o.crs_m(),
                 o.cuc_rad(),
                 o.cus_rad(),
                 o.cic_rad(),
                 o.cis_rad(),
                 o.toe_of_week_s(),
                 o.fit_interval_h(),
                 o.clock_bias_s(),
                 o.clock_drift_sps(),
                 o.clock_drift_rate_sps2(),
                 o.semi_major_axis_rate_mps(),
                 o.mean_motion_rate_radps2()}))
      return fail("non-finite orbital element");
    // Navigation satellites orbit between 20 000 and 45 000 km from the Earth's centre.
    if (o.semi_major_axis_m() < 2.0e7 || o.semi_major_axis_m() > 4.5e7 || o.eccentricity() < 0.0 ||
        o.eccentricity() >= 0.1)
      return fail("orbit outside the navigation constellations");
    if (o.toe_gps_ns() <= 0 || o.toc_gps_ns() <= 0 || o.group_delay_s_size() > 6)
      return fail("no reference time");
    gnss::KeplerEphemeris k;
    k.satellite = {*system, prn};
    k.iode = o.iode();
    k.iodc = o.iodc();
    k.accuracy_index = o.accuracy_index();
    k.health = o.health();
    k.week = o.week();
    k.code = o.code();
    k.flag = o.flag();
    k.toe_gps_ns = o.toe_gps_ns();
    k.toc_gps_ns = o.toc_gps_ns();
    k.transmission_gps_ns = o.transmission_gps_ns();
    k.semi_major_axis_m = o.semi_major_axis_m();
    k.eccentricity = o.eccentricity();
    k.inclination_rad = o.inclination_rad();
    k.right_ascension_rad = o.right_ascension_rad();
    k.argument_of_perigee_rad = o.argument_of_perigee_rad();
    k.mean_anomaly_rad = o.mean_anomaly_rad();
    k.mean_motion_correction_radps = o.mean_motion_correction_radps();
    k.right_ascension_rate_radps = o.right_ascension_rate_radps();
    k.inclination_rate_radps = o.inclination_rate_radps();
    k.crc_m = o.crc_m();
    k.crs_m = o.crs_m();
    k.cuc_rad = o.cuc_rad();
    k.cus_rad = o.cus_rad();
    k.cic_rad = o.cic_rad();
    k.cis_rad = o.cis_rad();
    k.toe_of_week_s = o.toe_of_week_s();
    k.fit_interval_h = o.fit_interval_h();
    k.clock_bias_s = o.clock_bias_s();
    k.clock_drift_sps = o.clock_drift_sps();
    k.clock_drift_rate_sps2 = o.clock_drift_rate_sps2();
    for (int i = 0; i < o.group_delay_s_size(); ++i) {
      if (!std::isfinite(o.group_delay_s(i))) return fail("non-finite group delay");
      k.group_delay_s[static_cast<std::size_t>(i)] = o.group_delay_s(i);
    }
    k.semi_major_axis_rate_mps = o.semi_major_axis_rate_mps();
    k.mean_motion_rate_radps2 = o.mean_motion_rate_radps2();
    return k;
  }
  const auto& o = m.glonass();
  if (*system != gnss::Constellation::glonass) return fail("state-vector orbit for a non-GLONASS satellite");
  if (o.frequency_channel() < -7 || o.frequency_channel() > 6)
    return fail("GLONASS frequency channel out of range");
  auto get3 = [](const v1::Vector3& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
  gnss::GlonassEphemeris g;
  g.satellite = {*system, prn};
  g.iode = o.iode();
  g.frequency_channel = o.frequency_channel();
  g.health = o.health();
  g.accuracy_index = o.accuracy_index();
  g.age_days = o.age_days();
  g.toe_gps_ns = o.toe_gps_ns();
  g.frame_time_gps_ns = o.frame_time_gps_ns();
  g.r_ecef_m = get3(o.r_ecef_m());
  g.v_ecef_mps = get3(o.v_ecef_mps());
  g.a_ecef_mps2 = get3(o.a_ecef_mps2());
  g.clock_bias_s = o.clock_bias_s();
  g.relative_frequency_bias = o.relative_frequency_bias();
  g.l1_l2_delay_s = o.l1_l2_delay_s();
  const double r = std::hypot(g.r_ecef_m[0], g.r_ecef_m[1], g.r_ecef_m[2]);
  if (!finite({g.r_ecef_m[0], g.r_ecef_m[1], g.r_ecef_m[2], g.v_ecef_mps[0], g.v_ecef_mps[1], g.v_ecef_mps[2],
               g.a_ecef_mps2[0], g.a_ecef_mps2[1], g.a_ecef_mps2[2], g.clock_bias_s,
               g.relative_frequency_bias, g.l1_l2_delay_s}) ||
      r < 2.0e7 || r > 3.0e7 || g.toe_gps_ns <= 0)
    return fail("GLONASS state outside the constellation");
  return g;
}

}  // namespace coopnav::services
