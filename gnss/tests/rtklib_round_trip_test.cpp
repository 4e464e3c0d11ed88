// Lossless conversion between coopnav's observation / ephemeris types and
// RTKLIB's obsd_t / eph_t / geph_t, on records RTKLIB itself read from real files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/testing/data.hpp"
#include "navigation_data_impl.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

void expect_same_time(gtime_t a, gtime_t b) {
  // Times travel as integer nanoseconds.
  EXPECT_LE(std::fabs(timediff(a, b)), 0.5e-9);
}

void expect_same_obsd(const obsd_t& a, const obsd_t& b) {
  expect_same_time(a.time, b.time);
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.rcv, b.rcv);
  for (int i = 0; i < NFREQ + NEXOBS; ++i) {
    EXPECT_EQ(a.code[i], b.code[i]);
    EXPECT_EQ(a.SNR[i], b.SNR[i]);
    EXPECT_EQ(a.LLI[i], b.LLI[i]);
    // Bit-exact: the doubles are copied, never rescaled.
    EXPECT_EQ(std::memcmp(&a.P[i], &b.P[i], sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.L[i], &b.L[i], sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.D[i], &b.D[i], sizeof(float)), 0);
  }
}

struct ObsFile {
  obs_t obs{};
  ~ObsFile() { freeobs(&obs); }
};

TEST(RtklibRoundTrip, GeonetObservationsSurviveBothWays) {
  const auto path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/30400920.05o");
  COOPNAV_REQUIRE_DATA(path, "RTKLIB GEONET observation file");
  ObsFile file;
  ASSERT_GT(readrnx(path->c_str(), 2, "", &file.obs, nullptr, nullptr), 0);
  sortobs(&file.obs);
  ASSERT_GT(file.obs.n, 100);
  int dual_frequency = 0;
  for (int i = 0; i < file.obs.n;) {
    int n = 1;
    while (i + n < file.obs.n && timediff(file.obs.data[i + n].time, file.obs.data[i].time) == 0.0) ++n;
    ObservationEpoch epoch;
    rtk::from_obsd_epoch(file.obs.data + i, n, &epoch);
    ASSERT_EQ(static_cast<int>(epoch.satellites.size()), n);
    EXPECT_EQ(epoch.receiver, 2);
    std::vector<obsd_t> back(static_cast<std::size_t>(n));
    ASSERT_EQ(rtk::to_obsd_epoch(epoch, back.data(), n), n);
    for (int k = 0; k < n; ++k) expect_same_obsd(file.obs.data[i + k], back[static_cast<std::size_t>(k)]);
    for (const auto& sat : epoch.satellites) dual_frequency += sat.signals[1].carrier_phase_cycles != 0.0;
    i += n;
  }
  EXPECT_GT(dual_frequency, 100);  // L2 slots are carried too
}

TEST(RtklibRoundTrip, ObservationWithEveryFieldSet) {
  SatelliteObservation sat;
  sat.satellite = {Constellation::galileo, 36};
  for (int i = 0; i < kSignalSlots; ++i) {
    auto& s = sat.signals[static_cast<std::size_t>(i)];
    s.rtklib_code = static_cast<std::uint8_t>(1 + i);
    s.pseudorange_m = 2.3e7 + 0.123456789 * i;
    s.carrier_phase_cycles = -1.2e8 + 1.0 / 3.0 * i;
    s.doppler_hz = -1234.5625f + static_cast<float>(i);
    s.cn0_millidbhz = static_cast<std::uint16_t>(45250 + i);
    s.loss_of_lock = static_cast<std::uint8_t>(i % 4);
  }
  const GpsTimeNs t = gps_time_from_week_tow(2290, 345600.123456789);
  obsd_t raw{};
  ASSERT_TRUE(rtk::to_obsd(sat, t, 1, &raw));
  EXPECT_EQ(rtk::from_gtime(raw.time), t);
  SatelliteObservation back;
  ASSERT_TRUE(rtk::from_obsd(raw, &back));
  EXPECT_EQ(back.satellite, sat.satellite);
  for (int i = 0; i < kSignalSlots; ++i) {
    const auto& a = sat.signals[static_cast<std::size_t>(i)];
    const auto& b = back.signals[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.rtklib_code, b.rtklib_code);
    EXPECT_EQ(a.pseudorange_m, b.pseudorange_m);
    EXPECT_EQ(a.carrier_phase_cycles, b.carrier_phase_cycles);
    EXPECT_EQ(a.doppler_hz, b.doppler_hz);
    EXPECT_EQ(a.cn0_millidbhz, b.cn0_millidbhz);
    EXPECT_EQ(a.loss_of_lock, b.loss_of_lock);
  }
  EXPECT_STREQ(signal_code_name(CODE_L1C), "1C");
  EXPECT_STREQ(signal_code_name(0), "");
}

TEST(RtklibRoundTrip, UnknownSatelliteIsRefused) {
  SatelliteObservation sat;
  sat.satellite = {Constellation::gps, 99};
  obsd_t raw{};
  EXPECT_FALSE(rtk::to_obsd(sat, 0, 1, &raw));
  ObservationEpoch epoch;
  epoch.satellites = {sat};
  obsd_t out[1];
  EXPECT_EQ(rtk::to_obsd_epoch(epoch, out, 1), 0);
}

void expect_same_eph(const eph_t& a, const eph_t& b) {
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.iode, b.iode);
  EXPECT_EQ(a.iodc, b.iodc);
  EXPECT_EQ(a.sva, b.sva);
  EXPECT_EQ(a.svh, b.svh);
  EXPECT_EQ(a.week, b.week);
  EXPECT_EQ(a.code, b.code);
  EXPECT_EQ(a.flag, b.flag);
  expect_same_time(a.toe, b.toe);
  expect_same_time(a.toc, b.toc);
  expect_same_time(a.ttr, b.ttr);
  const double* da = &a.A;
  const double* db = &b.A;
  // A .. ndot are contiguous doubles: A e i0 OMG0 omg M0 deln OMGd idot crc crs cuc cus cic cis toes fit f0
  // f1 f2 tgd[6] Adot ndot
  const std::size_t count = static_cast<std::size_t>(&a.ndot - &a.A) + 1;
  ASSERT_EQ(count, 28u);
  EXPECT_EQ(std::memcmp(da, db, count * sizeof(double)), 0);
}

TEST(RtklibRoundTrip, GpsEphemeridesSurviveBothWays) {
  const auto path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(path, "RTKLIB GEONET navigation file");
  const NavigationData nav = NavigationData::from_rinex(path->string());
  const nav_t& raw = nav.impl().nav;
  ASSERT_GT(raw.n, 20);
  for (int i = 0; i < raw.n; ++i) {
    KeplerEphemeris k;
    ASSERT_TRUE(rtk::from_eph(raw.eph[i], &k));
    EXPECT_EQ(k.satellite.system, Constellation::gps);
    eph_t back{};
    ASSERT_TRUE(rtk::to_eph(k, &back));
    expect_same_eph(raw.eph[i], back);
  }
  // A navigation set rebuilt from the converted records gives the same orbits.
  NavigationData rebuilt;
  for (const Ephemeris& e : nav.ephemerides()) ASSERT_TRUE(rebuilt.add(e));
  EXPECT_EQ(rebuilt.ephemeris_count(), nav.ephemeris_count());
  for (const Ephemeris& e : nav.ephemerides()) EXPECT_TRUE(rebuilt.add(e));  // same records replace
  EXPECT_EQ(rebuilt.ephemeris_count(), nav.ephemeris_count());
  const KeplerEphemeris first = std::get<KeplerEphemeris>(nav.ephemerides().front());
  const auto a = nav.satellite_state(first.satellite, first.toe_gps_ns + 60 * kNsPerSecond);
  const auto b = rebuilt.satellite_state(first.satellite, first.toe_gps_ns + 60 * kNsPerSecond);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->r_ecef_m, b->r_ecef_m);
  EXPECT_EQ(a->clock_bias_s, b->clock_bias_s);
}

TEST(RtklibRoundTrip, GlonassEphemeridesSurviveBothWays) {
  const auto path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc0910.09g");
  COOPNAV_REQUIRE_DATA(path, "RTKLIB GLONASS navigation file");
  const NavigationData nav = NavigationData::from_rinex(path->string());
  const nav_t& raw = nav.impl().nav;
  ASSERT_GT(raw.ng, 20);
  for (int i = 0; i < raw.ng; ++i) {
    const geph_t& a = raw.geph[i];
    GlonassEphemeris g;
    ASSERT_TRUE(rtk::from_geph(a, &g));
    geph_t b{};
    ASSERT_TRUE(rtk::to_geph(g, &b));
    EXPECT_EQ(a.sat, b.sat);
    EXPECT_EQ(a.iode, b.iode);
    EXPECT_EQ(a.frq, b.frq);
    EXPECT_EQ(a.svh, b.svh);
    EXPECT_EQ(a.sva, b.sva);
    EXPECT_EQ(a.age, b.age);
    expect_same_time(a.toe, b.toe);
    expect_same_time(a.tof, b.tof);
    EXPECT_EQ(std::memcmp(a.pos, b.pos, sizeof a.pos), 0);
    EXPECT_EQ(std::memcmp(a.vel, b.vel, sizeof a.vel), 0);
    EXPECT_EQ(std::memcmp(a.acc, b.acc, sizeof a.acc), 0);
    EXPECT_EQ(a.taun, b.taun);
    EXPECT_EQ(a.gamn, b.gamn);
    EXPECT_EQ(a.dtaun, b.dtaun);
  }
  NavigationData rebuilt;
  for (const Ephemeris& e : nav.ephemerides()) ASSERT_TRUE(rebuilt.add(e));
  EXPECT_EQ(rebuilt.ephemeris_count(), nav.ephemeris_count());
}

TEST(RtklibRoundTrip, GpsTimeThroughGtime) {
  for (GpsTimeNs t : {GpsTimeNs{0}, gps_time_from_week_tow(1316, 0.000000001),
                      gps_time_from_week_tow(2300, 604799.999999999)}) {
    EXPECT_EQ(rtk::from_gtime(rtk::to_gtime(t)), t);
  }
}

}  // namespace
}  // namespace coopnav::gnss
