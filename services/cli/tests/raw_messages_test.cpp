// gnss/raw at the bus edge: an epoch survives the round trip through the message, and bad
// satellites, signals and epochs from a sender are dropped and counted, never passed on.
#include <gtest/gtest.h>

#include <limits>

#include "coopnav/gnss/observable_simulator.hpp"
#include "raw_messages.hpp"

namespace coopnav::cli {
namespace {

gnss::ObservationEpoch simulated_epoch() {
  const gnss::GpsTimeNs t0 = gnss::gps_time_from_week_tow(2244, 36030.0);
  static const gnss::NavigationData nav = gnss::make_nominal_constellation(t0, 2.0, true, false);
  gnss::ObservableSimOptions o;
  o.galileo = false;
  o.second_frequency = true;
  gnss::ObservableSimulator sim(nav, o);
  const int rx = sim.add_receiver(3);
  return sim.observe(rx, t0 + 60'000'000'000, Eigen::Vector3d(4157177.0658, 671230.4766, 4774767.0311), Eigen::Vector3d::Zero());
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

}  // namespace
}  // namespace coopnav::cli
