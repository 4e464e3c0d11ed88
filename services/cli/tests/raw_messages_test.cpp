// gnss/raw at the bus edge: an epoch survives the round trip through the message, and bad
// satellites, signals and epochs from a sender are dropped and counted, never passed on; the
// same for broadcast ephemerides on gnss/ephemeris.
#include "coopnav/services/raw_messages.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::services {
namespace {

gnss::ObservationEpoch simulated_epoch() {
  const gnss::GpsTimeNs t0 = gnss::gps_time_from_week_tow(2244, 36030.0);
  static const gnss::NavigationData nav = gnss::make_nominal_constellation(t0, 2.0, true, false);
  gnss::ObservableSimOptions o;
  o.galileo = false;
  o.second_frequency = true;
  gnss::ObservableSimulator sim(nav, o);
  const int rx = sim.add_receiver(3);
  return sim.observe(rx, t0 + 60'000'000'000, Eigen::Vector3d(4157177.0658, 671230.4766, 4774767.0311),
                     Eigen::Vector3d::Zero());
}

TEST(RawMessages, EpochRoundTripLosesNothing) {
  const gnss::ObservationEpoch e = simulated_epoch();
  ASSERT_GE(e.satellites.size(), 5u);
  v1::GnssRawEpoch m;
  to_message(e, m);
  RawRejects rejects;
  const auto back = from_message(m, rejects, nullptr);
  ASSERT_TRUE(back);
  EXPECT_EQ(rejects.satellites + rejects.signals, 0u);
  EXPECT_EQ(back->t_gps_ns, e.t_gps_ns);
  ASSERT_EQ(back->satellites.size(), e.satellites.size());
  for (std::size_t i = 0; i < e.satellites.size(); ++i) {
    EXPECT_EQ(back->satellites[i].satellite, e.satellites[i].satellite);
    for (int f = 0; f < 2; ++f) {
      const auto& a = e.satellites[i].signals[static_cast<std::size_t>(f)];
      const auto& b = back->satellites[i].signals[static_cast<std::size_t>(f)];
      EXPECT_EQ(a.rtklib_code, b.rtklib_code);
      EXPECT_EQ(a.pseudorange_m, b.pseudorange_m);
      EXPECT_EQ(a.carrier_phase_cycles, b.carrier_phase_cycles);
      EXPECT_EQ(a.cn0_millidbhz, b.cn0_millidbhz);
    }
  }
}

TEST(RawMessages, GarbageIsDroppedAndCounted) {
  v1::GnssRawEpoch m;
  to_message(simulated_epoch(), m);
  const int good = m.satellites_size();
  auto* unknown = m.add_satellites();  // no constellation
  unknown->mutable_satellite()->set_prn(3);
  unknown->add_signals()->set_rtklib_code(1);
  auto* dup = m.add_satellites();
  *dup = m.satellites(0);  // the same satellite twice
  auto* bad_slot = m.mutable_satellites(1)->add_signals();
  bad_slot->set_rtklib_code(1);
  bad_slot->set_frequency_slot(99);
  RawRejects rejects;
  const auto e = from_message(m, rejects, nullptr);
  ASSERT_TRUE(e);
  EXPECT_EQ(static_cast<int>(e->satellites.size()), good);
  EXPECT_EQ(rejects.satellites, 2u);
  EXPECT_EQ(rejects.signals, 1u);

  v1::GnssRawEpoch untimed;
  std::string why;
  EXPECT_FALSE(from_message(untimed, rejects, &why));
  EXPECT_EQ(why, "no time tag");
  v1::GnssRawEpoch huge;
  huge.mutable_header()->set_t_gps_ns(1);
  for (int i = 0; i < 200; ++i) huge.add_satellites();
  EXPECT_FALSE(from_message(huge, rejects, &why));
  EXPECT_EQ(why, "more satellites than a receiver tracks");
}

// gnss/ephemeris: RTKLIB's GEONET navigation file through the message and back, field for field;
// GLONASS state vectors too; orbits no constellation flies are refused with the reason.
TEST(EphemerisMessages, RoundTripLosesNothingAndBadOrbitsAreRefused) {
  const auto dir = testing::rtklib_test_data_dir();
  const auto path = testing::data_file(dir, "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(path, "RTKLIB GEONET navigation file (scripts/setup)");
  const gnss::NavigationData nav = gnss::NavigationData::from_rinex(path->string());
  const auto all = nav.ephemerides();
  ASSERT_GT(all.size(), 20u);
  for (const auto& e : all) {
    v1::GnssEphemeris m;
    to_message(e, m);
    std::string why;
    const auto back = from_message(m, &why);
    ASSERT_TRUE(back) << why;
    const auto& a = std::get<gnss::KeplerEphemeris>(e);
    const auto& b = std::get<gnss::KeplerEphemeris>(*back);
    EXPECT_EQ(a.satellite, b.satellite);
    EXPECT_EQ(a.iode, b.iode);
    EXPECT_EQ(a.toe_gps_ns, b.toe_gps_ns);
    EXPECT_EQ(a.transmission_gps_ns, b.transmission_gps_ns);
    EXPECT_EQ(a.semi_major_axis_m, b.semi_major_axis_m);
    EXPECT_EQ(a.mean_anomaly_rad, b.mean_anomaly_rad);
    EXPECT_EQ(a.clock_bias_s, b.clock_bias_s);
    EXPECT_EQ(a.group_delay_s, b.group_delay_s);
    EXPECT_EQ(ephemeris_key(e), satellite_key(a.satellite));
  }
  gnss::GlonassEphemeris g;
  g.satellite = {gnss::Constellation::glonass, 7};
  g.frequency_channel = 5;
  g.toe_gps_ns = std::get<gnss::KeplerEphemeris>(all.front()).toe_gps_ns;
  g.r_ecef_m = {1.2e7, -1.9e7, 8.0e6};
  g.v_ecef_mps = {1500.0, 900.0, -2900.0};
  g.clock_bias_s = 1e-5;
  v1::GnssEphemeris gm;
  to_message(gnss::Ephemeris(g), gm);
  const auto gb = from_message(gm, nullptr);
  ASSERT_TRUE(gb);
  EXPECT_EQ(std::get<gnss::GlonassEphemeris>(*gb).r_ecef_m, g.r_ecef_m);
  EXPECT_EQ(std::get<gnss::GlonassEphemeris>(*gb).frequency_channel, 5);
  EXPECT_EQ(ephemeris_key(g), "R07");

  v1::GnssEphemeris bad;
  to_message(all.front(), bad);
  std::string why;
  bad.mutable_kepler()->set_semi_major_axis_m(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(from_message(bad, &why));
  EXPECT_EQ(why, "non-finite orbital element");
  bad.mutable_kepler()->set_semi_major_axis_m(7.0e6);  // low Earth orbit
  EXPECT_FALSE(from_message(bad, &why));
  bad.mutable_kepler()->set_semi_major_axis_m(2.656e7);
  bad.mutable_kepler()->mutable_satellite()->set_prn(0);
  EXPECT_FALSE(from_message(bad, &why));
  EXPECT_EQ(why, "unknown satellite");
  v1::GnssEphemeris iono;
  iono.mutable_iono_utc()->add_ionosphere(1e-8);
  EXPECT_FALSE(from_message(iono, &why));
  EXPECT_FALSE(ionosphere_utc_from_message(gm, &why));  // an orbit is not ionosphere/UTC
  gm.mutable_glonass()->set_frequency_channel(9);
  EXPECT_FALSE(from_message(gm, &why));
}

TEST(EphemerisMessages, IonosphereUtcRoundTripAndBadValuesRefused) {
  const auto path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(path, "RTKLIB GEONET navigation file (scripts/setup)");
  const auto held = gnss::NavigationData::from_rinex(path->string()).ionosphere_utc();
  ASSERT_EQ(held.size(), 1u);
  v1::GnssEphemeris m;
  to_message(held.front(), m);
  EXPECT_EQ(m.iono_utc().ionosphere_size(), 8);
  EXPECT_EQ(ionosphere_utc_key(held.front().constellation), "iono/GPS");
  std::string why;
  const auto back = ionosphere_utc_from_message(m, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(*back, held.front());

  gnss::IonosphereUtc gal;
  gal.constellation = gnss::Constellation::galileo;
  gal.ionosphere = {61.5, 0.2, 0.003, 0, 0, 0, 0, 0};
  v1::GnssEphemeris gm;
  to_message(gal, gm);
  EXPECT_EQ(gm.iono_utc().ionosphere_size(), 4);  // Galileo keeps four values
  EXPECT_EQ(ionosphere_utc_key(gnss::Constellation::galileo), "iono/GAL");
  ASSERT_TRUE(ionosphere_utc_from_message(gm, &why)) << why;

  v1::GnssEphemeris bad = m;
  bad.mutable_iono_utc()->set_ionosphere(3, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(ionosphere_utc_from_message(bad, &why));
  EXPECT_EQ(why, "non-finite ionosphere parameter");
  bad = gm;
  bad.mutable_iono_utc()->add_ionosphere(1.0);  // a fifth Galileo value
  EXPECT_FALSE(ionosphere_utc_from_message(bad, &why));
  EXPECT_EQ(why, "too many ionosphere/UTC values");
  bad = m;
  bad.mutable_iono_utc()->set_constellation(v1::CONSTELLATION_GLONASS);
  EXPECT_FALSE(ionosphere_utc_from_message(bad, &why));
  v1::GnssEphemeris empty;
  empty.mutable_iono_utc()->set_constellation(v1::CONSTELLATION_GPS);
  EXPECT_FALSE(ionosphere_utc_from_message(empty, &why));
  EXPECT_EQ(why, "no ionosphere/UTC values");
}

}  // namespace
}  // namespace coopnav::services
