// Broadcast ephemerides as decoded from a receiver or a RINEX navigation file.
// Field for field the content of RTKLIB's eph_t / geph_t, in SI units, so that
// conversions in both directions lose nothing (times to the nanosecond).
#pragma once

#include <array>
#include <variant>

#include "coopnav/gnss/satellite.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::gnss {

// Keplerian broadcast orbit: GPS LNAV, Galileo I/NAV and F/NAV, BeiDou D1/D2, QZSS.
struct KeplerEphemeris {
  SatelliteId satellite;
  int iode = 0, iodc = 0;
  int accuracy_index = 0;  // URA index (GPS) / SISA index (Galileo)
  int health = 0;          // 0: healthy
  int week = 0;            // GPS week (Galileo: Galileo week, BeiDou: BDT week), as RTKLIB stores it
  int code = 0;  // GPS: codes on L2; Galileo: data source bits (RINEX 3.03: 1 I/NAV E1-B, 2 F/NAV, ...)
  int flag = 0;  // GPS: L2 P data flag; BeiDou: 1 IGSO/MEO, 2 GEO
  GpsTimeNs toe_gps_ns = 0, toc_gps_ns = 0, transmission_gps_ns = 0;
  double semi_major_axis_m = 0.0, eccentricity = 0.0, inclination_rad = 0.0;
  double right_ascension_rad = 0.0, argument_of_perigee_rad = 0.0, mean_anomaly_rad = 0.0;
  double mean_motion_correction_radps = 0.0, right_ascension_rate_radps = 0.0, inclination_rate_radps = 0.0;
  double crc_m = 0.0, crs_m = 0.0, cuc_rad = 0.0, cus_rad = 0.0, cic_rad = 0.0, cis_rad = 0.0;
  double toe_of_week_s = 0.0;
  double fit_interval_h = 0.0;
  double clock_bias_s = 0.0, clock_drift_sps = 0.0, clock_drift_rate_sps2 = 0.0;  // af0 af1 af2
  std::array<double, 6> group_delay_s{};  // GPS: TGD; Galileo: BGD E1/E5a, E1/E5b; BeiDou: TGD1, TGD2, ...
  double semi_major_axis_rate_mps = 0.0, mean_motion_rate_radps2 = 0.0;  // CNAV only
};

// GLONASS broadcast state vector.
struct GlonassEphemeris {
  SatelliteId satellite;
  int iode = 0;
  int frequency_channel = 0;
  int health = 0, accuracy_index = 0, age_days = 0;
  GpsTimeNs toe_gps_ns = 0, frame_time_gps_ns = 0;
  std::array<double, 3> r_ecef_m{}, v_ecef_mps{}, a_ecef_mps2{};
  double clock_bias_s = 0.0;             // tau_n
  double relative_frequency_bias = 0.0;  // gamma_n
  double l1_l2_delay_s = 0.0;            // delta tau_n
};

using Ephemeris = std::variant<KeplerEphemeris, GlonassEphemeris>;

}  // namespace coopnav::gnss
