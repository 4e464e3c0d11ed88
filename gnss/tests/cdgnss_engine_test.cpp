// CDGNSS engine behaviour on the real GEONET pair: pairing by GPS time rather
// than arrival, late / missing / duplicate / backwards epochs, bad observables,
// health counters, resets, deputies joining and leaving.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

struct Pair {
  RinexObservations chief, deputy;
  NavigationData nav;
};

const Pair* geonet() {
  static const Pair* pair = []() -> const Pair* {
    const auto dir = testing::rtklib_test_data_dir();
    const auto b = testing::data_file(dir, "rinex/07590920.05o");
    const auto r = testing::data_file(dir, "rinex/30400920.05o");
    const auto n = testing::data_file(dir, "rinex/07590920.05n");
    if (!b || !r || !n) return nullptr;
    return new Pair{read_rinex_observations(b->string(), 2), read_rinex_observations(r->string(), 1),
                    NavigationData::from_rinex(n->string())};
  }();
  return pair;
}

#define REQUIRE_GEONET()                                                              \
  const Pair* data = geonet();                                                        \
  COOPNAV_REQUIRE_DATA(data, "RTKLIB GEONET pair 0759/3040");                         \
  const std::size_t n_epochs = std::min<std::size_t>(40, data->deputy.epochs.size()); \
  (void)n_epochs

using Results = std::map<std::pair<DeputyId, GpsTimeNs>, CdgnssBaseline>;

CdgnssEngine make_engine(const Pair& data, Results* out, CdgnssOptions options = {}) {
  return CdgnssEngine(data.nav, options, [out](const CdgnssBaseline& b) {
    (*out)[{b.deputy, b.t_gps_ns}] = b;
  });
}

// Chief then deputy, epoch by epoch.
Results in_order(const Pair& data, std::size_t n) {
  Results out;
  CdgnssEngine engine = make_engine(data, &out);
  engine.add_deputy(1);
  for (std::size_t i = 0; i < n; ++i) {
    engine.push_chief(data.chief.epochs[i]);
    engine.push_deputy(1, data.deputy.epochs[i]);
  }
  return out;
}

void expect_same(const CdgnssBaseline& a, const CdgnssBaseline& b) {
  EXPECT_EQ(a.r_sd_ned_m, b.r_sd_ned_m);
  EXPECT_EQ(a.cov_r_sd_ned_m2, b.cov_r_sd_ned_m2);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.ratio, b.ratio);
}

TEST(CdgnssEngine, DeputyAheadOfChiefGivesTheSameBaselines) {
  REQUIRE_GEONET();
  const Results reference = in_order(*data, n_epochs);
  ASSERT_EQ(reference.size(), n_epochs);
  Results out;
  CdgnssEngine engine = make_engine(*data, &out);
  engine.add_deputy(1);
  // The deputy's stream runs 3 epochs ahead of the chief's (the chief link is slow).
  for (std::size_t i = 0; i < n_epochs + 3; ++i) {
    if (i < n_epochs) engine.push_deputy(1, data->deputy.epochs[i]);
    if (i >= 3) engine.push_chief(data->chief.epochs[i - 3]);
  }
  ASSERT_EQ(out.size(), reference.size());
  for (const auto& [key, b] : reference) expect_same(out.at(key), b);
  EXPECT_EQ(engine.health(1)->unmatched_epochs, 0u);
}

TEST(CdgnssEngine, ChiefAheadOfDeputyGivesTheSameBaselines) {
  REQUIRE_GEONET();
  const Results reference = in_order(*data, n_epochs);
  Results out;
  CdgnssOptions options;
  options.buffered_epochs = 8;
  CdgnssEngine engine = make_engine(*data, &out, options);
  engine.add_deputy(1);
  for (std::size_t i = 0; i < n_epochs + 5; ++i) {
    if (i < n_epochs) engine.push_chief(data->chief.epochs[i]);
    if (i >= 5) engine.push_deputy(1, data->deputy.epochs[i - 5]);  // 5 epochs late: within the buffer
  }
  ASSERT_EQ(out.size(), reference.size());
  for (const auto& [key, b] : reference) expect_same(out.at(key), b);
}

TEST(CdgnssEngine, DuplicateBackwardsAndMissingEpochsAreCounted) {
  REQUIRE_GEONET();
  Results out;
  CdgnssEngine engine = make_engine(*data, &out);
  engine.add_deputy(7);
  std::size_t chief_skipped = 0;
  for (std::size_t i = 0; i < n_epochs; ++i) {
    if (i % 10 == 5) {
      ++chief_skipped;  // the chief lost this epoch
    } else {
      engine.push_chief(data->chief.epochs[i]);
    }
    engine.push_deputy(7, data->deputy.epochs[i]);
    engine.push_deputy(7, data->deputy.epochs[i]);                 // sent twice
    if (i > 2) engine.push_deputy(7, data->deputy.epochs[i - 2]);  // a stale retransmission
  }
  engine.push_chief(data->chief.epochs[n_epochs - 1]);  // duplicate chief epoch
  const DeputyHealth& h = *engine.health(7);
  EXPECT_EQ(h.duplicate_epochs, n_epochs);
  EXPECT_EQ(h.backwards_epochs, n_epochs - 3);
  EXPECT_EQ(h.unmatched_epochs, chief_skipped);
  EXPECT_EQ(out.size(), n_epochs - chief_skipped);
  EXPECT_EQ(h.epochs_solved, out.size());
  EXPECT_EQ(engine.chief_health().duplicate_epochs, 1u);
}

TEST(CdgnssEngine, ChiefTimeGoingBackwardsIsRefused) {
  REQUIRE_GEONET();
  Results out;
  CdgnssEngine engine = make_engine(*data, &out);
  engine.push_chief(data->chief.epochs[5]);
  engine.push_chief(data->chief.epochs[4]);
  EXPECT_EQ(engine.chief_health().backwards_epochs, 1u);
  EXPECT_EQ(engine.chief_health().epochs_received, 2u);
}

TEST(CdgnssEngine, NonFiniteAndAbsurdObservablesAreRemovedAndCounted) {
  REQUIRE_GEONET();
  const Results reference = in_order(*data, n_epochs);
  Results out;
  CdgnssEngine engine = make_engine(*data, &out);
  engine.add_deputy(1);
  std::uint64_t poisoned = 0;
  for (std::size_t i = 0; i < n_epochs; ++i) {
    ObservationEpoch deputy = data->deputy.epochs[i];
    // An extra satellite record made only of garbage: removed entirely, solution unchanged.
    SatelliteObservation garbage = deputy.satellites.front();
    garbage.satellite.prn = 32;
    for (auto& s : garbage.signals) {
      if (s.pseudorange_m != 0.0) {
        s.pseudorange_m = std::numeric_limits<double>::quiet_NaN();
        ++poisoned;
      }
      if (s.carrier_phase_cycles != 0.0) {
        s.carrier_phase_cycles = std::numeric_limits<double>::infinity();
        ++poisoned;
      }
      if (s.doppler_hz != 0.0f) {
        s.doppler_hz = 1e9f;
        ++poisoned;
      }
    }
    bool known = false;
    for (const auto& sat : deputy.satellites) known = known || sat.satellite == garbage.satellite;
    if (!known)
      deputy.satellites.push_back(garbage);
    else
      poisoned = 0;
    engine.push_chief(data->chief.epochs[i]);
    engine.push_deputy(1, deputy);
  }
  ASSERT_GT(poisoned, 0u);
  EXPECT_EQ(engine.health(1)->rejected_signals, poisoned);
  ASSERT_EQ(out.size(), reference.size());
  for (const auto& [key, b] : reference) expect_same(out.at(key), b);
}

TEST(CdgnssEngine, DeputiesJoinAndLeaveAtAnyTime) {
  REQUIRE_GEONET();
  Results out;
  CdgnssEngine engine = make_engine(*data, &out);
  EXPECT_FALSE(engine.push_deputy(3, data->deputy.epochs[0]));  // unknown deputy
  constexpr int kDeputies = 20;
  for (DeputyId id = 1; id <= kDeputies; ++id) ASSERT_TRUE(engine.add_deputy(id));
  EXPECT_FALSE(engine.add_deputy(1));
  for (std::size_t i = 0; i < n_epochs; ++i) {
    engine.push_chief(data->chief.epochs[i]);
    if (i == 10) {
      EXPECT_TRUE(engine.remove_deputy(20));  // leaves: its engine is freed
      EXPECT_TRUE(engine.add_deputy(99));     // joins mid-run
    }
    for (DeputyId id : engine.deputies()) engine.push_deputy(id, data->deputy.epochs[i]);
  }
  EXPECT_FALSE(engine.has_deputy(20));
  EXPECT_FALSE(engine.remove_deputy(20));
  EXPECT_EQ(engine.health(20), nullptr);
  EXPECT_EQ(engine.deputies().size(), static_cast<std::size_t>(kDeputies));
  // Every deputy saw the same rover: the same baselines.
  const Results reference = in_order(*data, n_epochs);
  for (DeputyId id = 1; id < kDeputies; ++id) {
    for (const auto& [key, b] : reference) expect_same(out.at({id, key.second}), b);
    EXPECT_EQ(engine.health(id)->epochs_solved, n_epochs);
  }
  EXPECT_EQ(engine.health(99)->epochs_solved, n_epochs - 10);
  std::size_t from_20 = 0;
  for (const auto& [key, b] : out) from_20 += key.first == 20;
  EXPECT_EQ(from_20, 10u);
}

TEST(CdgnssEngine, OutageResetsTheFilterAndItRecovers) {
  REQUIRE_GEONET();
  Results out;
  CdgnssOptions options;
  options.reset_after_gap_s = 100.0;  // GEONET epochs are 30 s apart
  CdgnssEngine engine = make_engine(*data, &out, options);
  engine.add_deputy(1);
  for (std::size_t i = 0; i < n_epochs; ++i) {
    engine.push_chief(data->chief.epochs[i]);
    if (i < 10 || i >= 15) engine.push_deputy(1, data->deputy.epochs[i]);  // 150 s outage
  }
  const DeputyHealth& h = *engine.health(1);
  EXPECT_EQ(h.resets, 1u);
  EXPECT_EQ(h.epochs_solved, n_epochs - 5);
  EXPECT_EQ(h.last_status, FixStatus::fixed);
  EXPECT_TRUE(engine.reset_deputy(1));
  EXPECT_EQ(h.resets, 2u);
  EXPECT_FALSE(engine.reset_deputy(2));
}

TEST(CdgnssEngine, HealthReportsSatellitesRatioAndAge) {
  REQUIRE_GEONET();
  Results out;
  CdgnssEngine engine = make_engine(*data, &out);
  engine.add_deputy(1);
  for (std::size_t i = 0; i < n_epochs; ++i) {
    engine.push_chief(data->chief.epochs[i]);
    engine.push_deputy(1, data->deputy.epochs[i]);
  }
  const DeputyHealth& h = *engine.health(1);
  EXPECT_GE(h.satellites_used.gps, 5);
  EXPECT_EQ(h.satellites_used.galileo, 0);
  EXPECT_GT(h.last_ratio, 3.0);
  EXPECT_LT(std::fabs(h.last_age_s), 0.03);
  EXPECT_DOUBLE_EQ(h.fix_ratio(), 1.0);
  const CdgnssBaseline& last = out.rbegin()->second;
  EXPECT_EQ(last.status, FixStatus::fixed);
  EXPECT_GE(last.satellites, 5);
  // Moving base: the chief's position is its own SPP fix, metres from the surveyed point.
  EXPECT_LT((last.r_chief_ecef_m - data->chief.approx_position_ecef_m).norm(), 30.0);
  // NED and ECEF describe the same vector.
  EXPECT_NEAR(last.r_sd_ned_m.norm(), last.r_sd_ecef_m.norm(), 1e-9);
}

TEST(CdgnssEngine, InvalidOptionsAreClearErrors) {
  REQUIRE_GEONET();
  CdgnssOptions bad;
  bad.frequencies = 3;
  EXPECT_THROW(CdgnssEngine(data->nav, bad, nullptr), std::invalid_argument);
  CdgnssOptions no_base;
  no_base.mode = CdgnssMode::kinematic;
  EXPECT_THROW(CdgnssEngine(data->nav, no_base, nullptr), std::invalid_argument);
  CdgnssOptions none;
  none.gps = none.galileo = false;
  EXPECT_THROW(CdgnssEngine(data->nav, none, nullptr), std::invalid_argument);
}

TEST(Spp, PerEpochMatchesTheFileRun) {
  REQUIRE_GEONET();
  const auto fix = solve_spp(data->chief.epochs[3], data->nav);
  ASSERT_TRUE(fix.has_value());
  EXPECT_LT((fix->r_ecef_m - data->chief.approx_position_ecef_m).norm(), 30.0);
  EXPECT_GE(fix->satellites_used, 5);
  ObservationEpoch empty;
  EXPECT_FALSE(solve_spp(empty, data->nav).has_value());
  ObservationEpoch nan_epoch = data->chief.epochs[3];
  for (auto& sat : nan_epoch.satellites)
    sat.signals[0].pseudorange_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(solve_spp(nan_epoch, data->nav).has_value());  // no valid L1 pseudorange left
}

}  // namespace
}  // namespace coopnav::gnss

namespace coopnav::gnss {
namespace {

TEST(RinexReplay, AsFastAsPossibleAndPacedAndStoppable) {
  REQUIRE_GEONET();
  const auto& epochs = data->chief.epochs;
  std::size_t seen = 0;
  EXPECT_EQ(replay(epochs, 0.0, [&](const ObservationEpoch&) { return ++seen, true; }), epochs.size());
  EXPECT_EQ(seen, epochs.size());
  // Paced: 10 epochs 30 s apart at 3000x take at least 9 * 30 / 3000 s = 90 ms.
  const std::vector<ObservationEpoch> first(epochs.begin(), epochs.begin() + 10);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(replay(first, 3000.0, [](const ObservationEpoch&) { return true; }), 10u);
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(89));
  // Stops when the consumer says so.
  EXPECT_EQ(replay(epochs, 0.0, [](const ObservationEpoch& e) { return e.t_gps_ns < 0; }), 1u);
  EXPECT_THROW(read_rinex_observations("/nonexistent.obs"), std::runtime_error);
}

}  // namespace
}  // namespace coopnav::gnss
