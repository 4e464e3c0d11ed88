// GPS time as integer nanoseconds since the GPS epoch (1980-01-06 00:00:00 GPST).
// Every stamp in coopnav uses this type, taken at measurement time.
#pragma once

#include <cstdint>

namespace coopnav::gnss {

using GpsTimeNs = std::int64_t;

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
constexpr std::int64_t kSecondsPerWeek = 604'800;

constexpr GpsTimeNs gps_time_from_week_tow(int week, double tow_s) {
  return static_cast<GpsTimeNs>(week) * kSecondsPerWeek * kNsPerSecond +
         static_cast<GpsTimeNs>(tow_s * 1e9 + (tow_s >= 0 ? 0.5 : -0.5));
}

constexpr int gps_week(GpsTimeNs t) { return static_cast<int>(t / (kSecondsPerWeek * kNsPerSecond)); }

constexpr double gps_tow_s(GpsTimeNs t) {
  return static_cast<double>(t % (kSecondsPerWeek * kNsPerSecond)) * 1e-9;
}

}  // namespace coopnav::gnss
