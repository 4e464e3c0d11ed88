// Private: screening of observables before they reach RTKLIB, which trusts
// its input (a NaN pseudorange poisons a least-squares solution silently).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "rtklib_abi.hpp"

namespace coopnav::gnss::rtk {

// Plausible ranges for a receiver on or near the Earth: GNSS satellites are
// 19,000 to 42,000 km away, a receiver clock within +-1 ms (300 km) of GPST.
constexpr double kMinPseudorangeM = 1.0e7;
constexpr double kMaxPseudorangeM = 6.0e7;
constexpr double kMaxCarrierPhaseCycles = 1.0e12;
constexpr double kMaxDopplerHz = 1.0e5;

// Removes non-finite or absurd observables from n records of one epoch (the
// value becomes 0 = "not measured"), drops records left with nothing, drops
// repeated satellites, sorts by satellite as rtkpos requires. Returns the
// number of records kept; *rejected counts what was removed.
inline int screen_epoch(obsd_t* obs, int n, std::uint64_t* rejected) {
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    obsd_t& o = obs[i];
    bool any = false;
    for (int f = 0; f < NFREQ + NEXOBS; ++f) {
      if (o.P[f] != 0.0 &&
          (!std::isfinite(o.P[f]) || o.P[f] < kMinPseudorangeM || o.P[f] > kMaxPseudorangeM)) {
        o.P[f] = 0.0;
        ++*rejected;
      }
      if (o.L[f] != 0.0 && (!std::isfinite(o.L[f]) || std::fabs(o.L[f]) > kMaxCarrierPhaseCycles)) {
        o.L[f] = 0.0;
        ++*rejected;
      }
      if (o.D[f] != 0.0f && (!std::isfinite(o.D[f]) || std::fabs(o.D[f]) > kMaxDopplerHz)) {
        o.D[f] = 0.0f;
        ++*rejected;
      }
      any = any || o.P[f] != 0.0 || o.L[f] != 0.0;
    }
    if (!any || o.sat == 0 || o.sat > MAXSAT) continue;  // nothing usable in this record
    obs[kept++] = o;
  }
  std::sort(obs, obs + kept, [](const obsd_t& a, const obsd_t& b) { return a.sat < b.sat; });
  int unique = 0;
  for (int i = 0; i < kept; ++i) {
    if (unique > 0 && obs[unique - 1].sat == obs[i].sat) {
      ++*rejected;  // the same satellite twice in one epoch: keep the first
      continue;
    }
    obs[unique++] = obs[i];
  }
  return unique;
}

inline bool finite_time(const gtime_t& t) { return std::isfinite(t.sec) && t.sec >= 0.0 && t.sec < 1.0; }

}  // namespace coopnav::gnss::rtk
