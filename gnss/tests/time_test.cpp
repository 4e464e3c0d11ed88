#include "coopnav/gnss/time.hpp"

#include <gtest/gtest.h>

#include "coopnav/gnss/satellite.hpp"

namespace coopnav::gnss {

TEST(GpsTime, WeekAndTimeOfWeekRoundTrip) {
  const GpsTimeNs t = gps_time_from_week_tow(1316, 525600.25);
  EXPECT_EQ(gps_week(t), 1316);
  EXPECT_DOUBLE_EQ(gps_tow_s(t), 525600.25);
  EXPECT_EQ(t, (1316LL * 604800LL + 525600LL) * 1'000'000'000LL + 250'000'000LL);
}

TEST(SatelliteId, RinexNames) {
  EXPECT_EQ(to_string({Constellation::gps, 5}), "G05");
  EXPECT_EQ(to_string({Constellation::galileo, 11}), "E11");
  EXPECT_EQ(to_string({Constellation::beidou, 30}), "C30");
}

}  // namespace coopnav::gnss
