// Private: conversions between coopnav's gnss types and RTKLIB's.
#pragma once

#include <cmath>

#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/gnss/satellite.hpp"
#include "coopnav/gnss/time.hpp"
#include "rtklib_abi.hpp"

namespace coopnav::gnss::rtk {

// gtime_t counts GPST seconds with the time_t epoch (1970-01-01) as origin.
constexpr std::int64_t kGpsEpochUnixS = 315'964'800;

// The fraction is formed as RTKLIB's epoch2time forms it from a RINEX epoch line
// (seconds of the minute as the nearest double, less its whole seconds), so records
// converted from RINEX carry bit-identical time tags. It matters: a time tag one
// ulp (1e-16 s) off changes RTKLIB's fixed-solution covariance by up to tens of
// percent after some epochs (docs/gnss.md, "Comparison with rnx2rtkp").
inline gtime_t to_gtime(GpsTimeNs t_ns) {
  constexpr std::int64_t kNsPerMinute = 60 * kNsPerSecond;
  std::int64_t minutes = t_ns / kNsPerMinute;
  std::int64_t ns_in_minute = t_ns % kNsPerMinute;
  if (ns_in_minute < 0) {
    ns_in_minute += kNsPerMinute;
    minutes -= 1;
  }
  // Both operands are exact, so the quotient is correctly rounded, as strtod is.
  const double seconds_of_minute = static_cast<double>(ns_in_minute) / 1e9;
  const double whole_s = std::floor(seconds_of_minute);
  gtime_t t{};
  t.time = static_cast<time_t>(kGpsEpochUnixS + minutes * 60 + static_cast<std::int64_t>(whole_s));
  t.sec = seconds_of_minute - whole_s;
  return t;
}

inline GpsTimeNs from_gtime(gtime_t t) {
  return (static_cast<std::int64_t>(t.time) - kGpsEpochUnixS) * kNsPerSecond +
         static_cast<std::int64_t>(std::llround(t.sec * 1e9));
}

inline int to_rtklib_system(Constellation c) {
  switch (c) {
    case Constellation::gps:
      return SYS_GPS;
    case Constellation::glonass:
      return SYS_GLO;
    case Constellation::galileo:
      return SYS_GAL;
    case Constellation::beidou:
      return SYS_CMP;
    case Constellation::qzss:
      return SYS_QZS;
    case Constellation::sbas:
      return SYS_SBS;
    case Constellation::irnss:
      return SYS_IRN;
  }
  return SYS_NONE;
}

// RTKLIB satellite number (1..MAXSAT), 0 when the satellite is not representable.
inline int to_rtklib_sat(SatelliteId id) { return satno(to_rtklib_system(id.system), id.prn); }

inline bool from_rtklib_sat(int sat, SatelliteId* id) {
  int prn = 0;
  switch (satsys(sat, &prn)) {
    case SYS_GPS:
      id->system = Constellation::gps;
      break;
    case SYS_GLO:
      id->system = Constellation::glonass;
      break;
    case SYS_GAL:
      id->system = Constellation::galileo;
      break;
    case SYS_CMP:
      id->system = Constellation::beidou;
      break;
    case SYS_QZS:
      id->system = Constellation::qzss;
      break;
    case SYS_SBS:
      id->system = Constellation::sbas;
      break;
    case SYS_IRN:
      id->system = Constellation::irnss;
      break;
    default:
      return false;
  }
  id->prn = prn;
  return true;
}

// Observations. An RTKLIB epoch is a run of obsd_t with the same time and receiver.
// to_obsd returns false when RTKLIB has no number for the satellite.
bool to_obsd(const SatelliteObservation& in, GpsTimeNs t_gps_ns, std::uint8_t receiver, obsd_t* out);
bool from_obsd(const obsd_t& in, SatelliteObservation* out);
// Writes at most capacity records; returns how many, skipping satellites RTKLIB cannot number.
int to_obsd_epoch(const ObservationEpoch& in, obsd_t* out, int capacity);
// Converts n records of one epoch (time and receiver from the first record).
void from_obsd_epoch(const obsd_t* in, int n, ObservationEpoch* out);

// Ephemerides. Return false when the satellite number is not valid.
bool to_eph(const KeplerEphemeris& in, eph_t* out);
bool from_eph(const eph_t& in, KeplerEphemeris* out);
bool to_geph(const GlonassEphemeris& in, geph_t* out);
bool from_geph(const geph_t& in, GlonassEphemeris* out);

}  // namespace coopnav::gnss::rtk
