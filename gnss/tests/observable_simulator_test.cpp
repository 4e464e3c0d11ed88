// Simulated observables through the CDGNSS engine: chief and deputy about 100 m
// apart, both moving, 5 Hz, GPS + Galileo L1/E1, broadcast orbits of the
// Spirent navigation files. The fixed baseline against the simulated truth.
#include "coopnav/gnss/observable_simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "coopnav/core/frames.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

struct GalileoSelection {
  GalileoMessage saved = selected_galileo_message();
  explicit GalileoSelection(GalileoMessage m) { select_galileo_message(m); }
  ~GalileoSelection() { select_galileo_message(saved); }
};

struct SimRun {
  std::vector<CdgnssBaseline> baselines;
  std::vector<Eigen::Vector3d> truth_ned;  // per baseline
  DeputyHealth health;
  double first_fix_s = -1.0;
};

SimRun simulate(const NavigationData& nav, std::uint64_t seed, bool with_slip_and_outage) {
  ObservableSimOptions o;
  o.seed = seed;
  ObservableSimulator sim(nav, o);
  const int chief_rx = sim.add_receiver();
  const int deputy_rx = sim.add_receiver();
  const Eigen::Vector3d start(4157177.0658, 671230.4766, 4774767.0311);  // Spirent base, Stuttgart
  const double lat = core::deg_to_rad(48.780735783), lon = core::deg_to_rad(9.171992250);
  const Eigen::Matrix3d C = core::C_en(lat, lon);

  SimRun run;
  CdgnssOptions options;
  options.frequencies = 1;
  CdgnssEngine engine(nav, options, [&](const CdgnssBaseline& b) { run.baselines.push_back(b); });
  engine.add_deputy(1);
  const GpsTimeNs t0 = gps_time_from_week_tow(2244, 36030.0);
  std::vector<std::pair<GpsTimeNs, Eigen::Vector3d>> truth;
  constexpr int kEpochs = 5 * 180;  // 3 minutes at 5 Hz
  for (int k = 0; k < kEpochs; ++k) {
    const double s = k * 0.2;
    const GpsTimeNs t = t0 + static_cast<GpsTimeNs>(k) * 200'000'000;
    // Chief flies north at 5 m/s, climbing 0.5 m/s; the deputy circles 100 m east of it.
    const Eigen::Vector3d chief_ned(5.0 * s, 0.0, -0.5 * s);
    const Eigen::Vector3d chief_v_ned(5.0, 0.0, -0.5);
    const double w = 2 * M_PI / 60.0;
    const Eigen::Vector3d offset_ned(10.0 * std::sin(w * s), 100.0 + 10.0 * std::cos(w * s), -5.0);
    const Eigen::Vector3d offset_v_ned(10.0 * w * std::cos(w * s), -10.0 * w * std::sin(w * s), 0.0);
    const Eigen::Vector3d r_chief = start + C * chief_ned;
    const Eigen::Vector3d r_deputy = start + C * (chief_ned + offset_ned);
    const ObservationEpoch chief = sim.observe(chief_rx, t, r_chief, C * chief_v_ned, 2);
    const ObservationEpoch deputy = sim.observe(deputy_rx, t, r_deputy, C * (chief_v_ned + offset_v_ned), 1);
    if (with_slip_and_outage && k == 5 * 60) {
      // From the next epoch on, every deputy satellite slips by 7 cycles (the worst case).
      for (const auto& sat : deputy.satellites) sim.inject_cycle_slip(deputy_rx, sat.satellite, 7);
    }
    engine.push_chief(chief);
    const bool outage = with_slip_and_outage && k >= 5 * 100 && k < 5 * 130;  // 30 s without the deputy
    const std::size_t before = run.baselines.size();
    if (!outage) engine.push_deputy(1, deputy);
    if (run.baselines.size() > before) {
      // Truth r_s->d in NED at the chief (the start-point NED differs by < 1e-4 rad over 1 km).
      run.truth_ned.push_back(offset_ned);
      if (run.first_fix_s < 0 && run.baselines.back().status == FixStatus::fixed) run.first_fix_s = s;
    }
  }
  run.health = *engine.health(1);
  return run;
}

TEST(ObservableSimulator, FormationBaselineFixesToCentimetres) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "gnss/instinct_spirent_rtk");
  COOPNAV_REQUIRE_DATA(dir, "Spirent navigation files (../shared/data/gnss/instinct_spirent_rtk)");
  const GalileoSelection fnav(GalileoMessage::fnav);
  NavigationData nav = NavigationData::from_rinex(std::vector<std::string>{
      (*dir / "RINEX_GN_Spirent.23N").string(), (*dir / "RINEX_EN_Spirent.23L").string()});
  nav.clamp_galileo_accuracy();

  for (bool events : {false, true}) {
    const SimRun run = simulate(nav, 11, events);
    ASSERT_GT(run.baselines.size(), 500u);
    double h2 = 0, v2 = 0;
    int fixed = 0, fixed_after_outage = 0;
    double refix_s = -1;
    for (std::size_t i = 0; i < run.baselines.size(); ++i) {
      const CdgnssBaseline& b = run.baselines[i];
      if (b.status != FixStatus::fixed) continue;
      const Eigen::Vector3d err = b.r_sd_ned_m - run.truth_ned[i];
      h2 += err.head<2>().squaredNorm();
      v2 += err.z() * err.z();
      ++fixed;
      const double s = static_cast<double>(b.t_gps_ns - run.baselines.front().t_gps_ns) * 1e-9;
      if (events && s > 130.0) {
        ++fixed_after_outage;
        if (refix_s < 0) refix_s = s - 130.0;
      }
    }
    ASSERT_GT(fixed, 100);
    const double rms_h = std::sqrt(h2 / fixed), rms_v = std::sqrt(v2 / fixed);
    std::printf(
        "simulated %s: %zu solutions, %d fixed, first fix after %.1f s, RMS horizontal %.1f mm, vertical "
        "%.1f mm, resets %llu%s\n",
        events ? "with slip + 30 s outage" : "clean", run.baselines.size(), fixed, run.first_fix_s,
        1e3 * rms_h, 1e3 * rms_v, static_cast<unsigned long long>(run.health.resets),
        events ? (", re-fix " + std::to_string(refix_s) + " s after the outage").c_str() : "");
    EXPECT_GE(run.first_fix_s, 0.0);
    EXPECT_LT(run.first_fix_s, 60.0);
    EXPECT_LT(rms_h, 0.02);
    EXPECT_LT(rms_v, 0.04);
    if (events) {
      EXPECT_GT(fixed_after_outage, 100);  // recovered
      EXPECT_GE(refix_s, 0.0);
      EXPECT_LT(refix_s, 30.0);
    } else {
      EXPECT_GT(static_cast<double>(fixed) / static_cast<double>(run.baselines.size()), 0.7);
    }
  }
}

// Twenty deputies around one chief, all in one engine: each gets its own filter (its own
// baseline, its own truth), each fixes to centimetres; then half leave, their engines are
// freed and stop producing, and the other half keep fixing.
TEST(ObservableSimulator, TwentyDeputiesFixAndHalfLeave) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "gnss/instinct_spirent_rtk");
  COOPNAV_REQUIRE_DATA(dir, "Spirent navigation files (../shared/data/gnss/instinct_spirent_rtk)");
  const GalileoSelection fnav(GalileoMessage::fnav);
  NavigationData nav = NavigationData::from_rinex(std::vector<std::string>{
      (*dir / "RINEX_GN_Spirent.23N").string(), (*dir / "RINEX_EN_Spirent.23L").string()});
  nav.clamp_galileo_accuracy();

  constexpr int kDeputies = 20;
  constexpr int kEpochs = 5 * 60;      // 60 s at 5 Hz
  constexpr int kLeaveEpoch = 5 * 20;  // the even-numbered deputies leave after 20 s
  ObservableSimOptions o;
  o.seed = 23;
  ObservableSimulator sim(nav, o);
  const int chief_rx = sim.add_receiver();
  std::vector<int> deputy_rx;
  for (int i = 0; i < kDeputies; ++i) deputy_rx.push_back(sim.add_receiver());
  const Eigen::Vector3d start(4157177.0658, 671230.4766, 4774767.0311);  // Spirent base, Stuttgart
  const double lat = core::deg_to_rad(48.780735783), lon = core::deg_to_rad(9.171992250);
  const Eigen::Matrix3d C = core::C_en(lat, lon);

  // Deputy i sits at bearing 18 deg * i, 40..135 m from the chief, 2..11 m above or below it,
  // and circles its slot (radius 4..13 m, period 40..78 s, own phase).
  auto offset = [](int i, double s, Eigen::Vector3d* v_ned) {
    const double bearing = 2 * M_PI * i / kDeputies, range = 40.0 + 5.0 * i;
    const double down = (i % 2 ? 1.0 : -1.0) * (2.0 + 0.45 * i);
    const double radius = 4.0 + 0.45 * i, w = 2 * M_PI / (40.0 + 2.0 * i), phase = 0.7 * i;
    const Eigen::Vector3d slot(range * std::cos(bearing), range * std::sin(bearing), down);
    const double a = w * s + phase;
    *v_ned = Eigen::Vector3d(-radius * w * std::sin(a), radius * w * std::cos(a), 0.0);
    return Eigen::Vector3d(slot + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0.0));
  };

  struct PerDeputy {
    std::vector<Eigen::Vector3d> err_fixed_ned;  // fixed baseline minus truth
    double first_fix_s = -1.0;
    int solutions = 0, after_leave = 0, fixed_after_leave = 0;
  };
  std::vector<PerDeputy> per(kDeputies + 1);
  std::vector<Eigen::Vector3d> truth_ned(kDeputies + 1, Eigen::Vector3d::Zero());
  std::vector<ObservationEpoch> last_epoch(kDeputies + 1);
  double now_s = 0.0;
  bool left = false;
  CdgnssOptions options;
  options.frequencies = 1;
  CdgnssEngine engine(nav, options, [&](const CdgnssBaseline& b) {
    ASSERT_GE(b.deputy, 1u);
    ASSERT_LE(b.deputy, static_cast<DeputyId>(kDeputies));
    PerDeputy& d = per[b.deputy];
    ++d.solutions;
    if (left) {
      ++d.after_leave;
      d.fixed_after_leave += b.status == FixStatus::fixed;
    }
    if (b.status != FixStatus::fixed) return;
    if (d.first_fix_s < 0) d.first_fix_s = now_s;
    d.err_fixed_ned.push_back(b.r_sd_ned_m - truth_ned[b.deputy]);
  });
  for (DeputyId id = 1; id <= kDeputies; ++id) ASSERT_TRUE(engine.add_deputy(id));
  ASSERT_EQ(engine.deputies().size(), static_cast<std::size_t>(kDeputies));

  const GpsTimeNs t0 = gps_time_from_week_tow(2244, 36030.0);
  std::uint64_t refused_after_leave = 0;
  for (int k = 0; k < kEpochs; ++k) {
    now_s = k * 0.2;
    const GpsTimeNs t = t0 + static_cast<GpsTimeNs>(k) * 200'000'000;
    // The chief flies north-east at 5 m/s, climbing 0.5 m/s; the formation follows it.
    const Eigen::Vector3d chief_v_ned(3.5, 3.5, -0.5);
    const Eigen::Vector3d chief_ned = chief_v_ned * now_s;
    if (k == kLeaveEpoch) {
      for (DeputyId id = 2; id <= kDeputies; id += 2) ASSERT_TRUE(engine.remove_deputy(id));
      left = true;
    }
    engine.push_chief(sim.observe(chief_rx, t, start + C * chief_ned, C * chief_v_ned, 2));
    for (int i = 0; i < kDeputies; ++i) {
      const DeputyId id = static_cast<DeputyId>(i + 1);
      if (left && id % 2 == 0) {
        // The departed still transmit (their last epoch again, to keep the test short): refused.
        if (!engine.push_deputy(id, last_epoch[id])) ++refused_after_leave;
        continue;
      }
      Eigen::Vector3d offset_v_ned;
      truth_ned[id] = offset(i, now_s, &offset_v_ned);  // r_s->d, NED at the chief (< 1e-4 rad off)
      last_epoch[id] =
          sim.observe(deputy_rx[static_cast<std::size_t>(i)], t, start + C * (chief_ned + truth_ned[id]),
                      C * (chief_v_ned + offset_v_ned), 1);
      ASSERT_TRUE(engine.push_deputy(id, last_epoch[id]));
    }
  }

  // Half left: gone from the engine, refused every epoch since, no baseline after leaving.
  EXPECT_EQ(refused_after_leave, static_cast<std::uint64_t>(kDeputies / 2 * (kEpochs - kLeaveEpoch)));
  EXPECT_EQ(engine.deputies().size(), static_cast<std::size_t>(kDeputies / 2));
  double worst_h = 0.0, worst_v = 0.0, worst_first_fix_s = 0.0;
  int total_fixed = 0;
  for (DeputyId id = 1; id <= kDeputies; ++id) {
    SCOPED_TRACE("deputy " + std::to_string(id));
    const PerDeputy& d = per[id];
    const bool stayed = id % 2 == 1;
    EXPECT_EQ(engine.has_deputy(id), stayed);
    EXPECT_EQ(engine.health(id) != nullptr, stayed);
    if (!stayed) {
      EXPECT_FALSE(engine.remove_deputy(id));
      EXPECT_EQ(d.after_leave, 0);
    } else {
      EXPECT_GT(d.fixed_after_leave, 160);  // of 200 epochs: the rest continue, fixed
      EXPECT_EQ(engine.health(id)->epochs_solved, static_cast<std::uint64_t>(d.solutions));
      EXPECT_EQ(engine.health(id)->last_status, FixStatus::fixed);
    }
    ASSERT_GT(d.err_fixed_ned.size(), 80u);  // a leaver had 100 epochs
    double h2 = 0, v2 = 0;
    for (const auto& e : d.err_fixed_ned) {
      h2 += e.head<2>().squaredNorm();
      v2 += e.z() * e.z();
    }
    const double n = static_cast<double>(d.err_fixed_ned.size());
    const double rms_h = std::sqrt(h2 / n), rms_v = std::sqrt(v2 / n);
    EXPECT_GE(d.first_fix_s, 0.0);
    EXPECT_LT(d.first_fix_s, 15.0);
    EXPECT_LT(rms_h, 0.02);
    EXPECT_LT(rms_v, 0.04);
    worst_h = std::max(worst_h, rms_h);
    worst_v = std::max(worst_v, rms_v);
    worst_first_fix_s = std::max(worst_first_fix_s, d.first_fix_s);
    total_fixed += static_cast<int>(d.err_fixed_ned.size());
  }
  std::printf(
      "20 deputies, 10 leave at 20 s: %d fixed solutions, latest first fix %.1f s, worst RMS horizontal "
      "%.1f mm, vertical %.1f mm\n",
      total_fixed, worst_first_fix_s, 1e3 * worst_h, 1e3 * worst_v);
}

TEST(ObservableSimulator, NominalConstellationNeedsNoFiles) {
  const GpsTimeNs t0 = gps_time_from_week_tow(2244, 36030.0);
  const NavigationData nav = make_nominal_constellation(t0, 2.0);
  EXPECT_EQ(nav.ephemeris_count(), 48u * 2);
  // Orbit radius and period as designed.
  const auto g1 = nav.satellite_state({Constellation::gps, 1}, t0 + 600 * kNsPerSecond);
  const auto e1 = nav.satellite_state({Constellation::galileo, 1}, t0 + 600 * kNsPerSecond);
  ASSERT_TRUE(g1 && e1);
  EXPECT_NEAR(g1->r_ecef_m.norm(), 26'559'700.0, 1.0);
  EXPECT_NEAR(e1->r_ecef_m.norm(), 29'600'000.0, 1.0);
  // The same engine run as with the Spirent files: moving formation, GPS + Galileo L1/E1.
  const SimRun run = simulate(nav, 3, false);
  ASSERT_GT(run.baselines.size(), 800u);
  double h2 = 0;
  int fixed = 0;
  for (std::size_t i = 0; i < run.baselines.size(); ++i) {
    if (run.baselines[i].status != FixStatus::fixed) continue;
    h2 += (run.baselines[i].r_sd_ned_m - run.truth_ned[i]).head<2>().squaredNorm();
    ++fixed;
  }
  ASSERT_GT(fixed, 600);
  const double rms_h = std::sqrt(h2 / fixed);
  std::printf("nominal constellation: %d/%zu fixed, %d satellites, RMS horizontal %.1f mm\n", fixed,
              run.baselines.size(), run.baselines.back().satellites, 1e3 * rms_h);
  EXPECT_GE(run.baselines.back().satellites, 10);
  EXPECT_LT(rms_h, 0.02);
}

TEST(ObservableSimulator, DeterministicForASeed) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "gnss/instinct_spirent_rtk");
  COOPNAV_REQUIRE_DATA(dir, "Spirent navigation files");
  const NavigationData nav = NavigationData::from_rinex((*dir / "RINEX_GN_Spirent.23N").string());
  auto one = [&](std::uint64_t seed) {
    ObservableSimOptions o;
    o.seed = seed;
    o.galileo = false;
    o.second_frequency = true;
    ObservableSimulator sim(nav, o);
    const int rx = sim.add_receiver();
    return sim.observe(rx, gps_time_from_week_tow(2244, 36100.0),
                       Eigen::Vector3d(4157177.0658, 671230.4766, 4774767.0311), Eigen::Vector3d::Zero());
  };
  const ObservationEpoch a = one(5), b = one(5), c = one(6);
  ASSERT_GE(a.satellites.size(), 5u);
  ASSERT_EQ(a.satellites.size(), b.satellites.size());
  for (std::size_t i = 0; i < a.satellites.size(); ++i) {
    EXPECT_EQ(a.satellites[i].signals[0].pseudorange_m, b.satellites[i].signals[0].pseudorange_m);
    EXPECT_EQ(a.satellites[i].signals[1].carrier_phase_cycles,
              b.satellites[i].signals[1].carrier_phase_cycles);
    EXPECT_NE(a.satellites[i].signals[0].pseudorange_m, c.satellites[i].signals[0].pseudorange_m);
    EXPECT_EQ(a.satellites[i].signals[1].rtklib_code, 20);  // GPS L2 P(Y) (CODE_L2W)
    EXPECT_GT(a.satellites[i].signals[0].cn0_dbhz(), 35.0);
  }
}

// Shared errors keyed by time: two simulators (two processes) with the same seed and origin
// draw the same atmosphere and orbit errors, even when one starts 100 s later; without the
// origin they are drawn in call order and differ. Receiver noise, multipath and clock drift
// are off so that a pseudorange differs only by the shared errors.
TEST(ObservableSimulator, SharedErrorsKeyedByTimeAgreeAcrossSimulators) {
  const GpsTimeNs t0 = gps_time_from_week_tow(2244, 36030.0);
  const NavigationData nav = make_nominal_constellation(t0, 2.0, true, false);
  const Eigen::Vector3d r(4157177.0658, 671230.4766, 4774767.0311);
  auto run = [&](GpsTimeNs origin, double first_s) {
    ObservableSimOptions o;
    o.seed = 11;
    o.galileo = false;
    o.code_noise_zenith_m = o.phase_noise_zenith_m = o.multipath_code_m = o.multipath_phase_m = 0.0;
    o.clock_drift_sps = 0.0;
    o.shared_error_origin_gps_ns = origin;
    ObservableSimulator sim(nav, o);
    const int rx = sim.add_receiver(77);
    ObservationEpoch last;
    for (double t_s = first_s; t_s <= 200.0; t_s += 1.0)
      last = sim.observe(rx, t0 + static_cast<GpsTimeNs>(t_s * 1e9), r, Eigen::Vector3d::Zero());
    return last;
  };
  const ObservationEpoch a = run(t0, 0.0), b = run(t0, 100.0), c = run(0, 0.0), d = run(0, 100.0);
  ASSERT_GE(a.satellites.size(), 5u);
  ASSERT_EQ(a.satellites.size(), b.satellites.size());
  ASSERT_EQ(c.satellites.size(), d.satellites.size());
  double max_keyed = 0.0, max_call_order = 0.0;
  for (std::size_t i = 0; i < a.satellites.size(); ++i) {
    max_keyed = std::max(max_keyed, std::abs(a.satellites[i].signals[0].pseudorange_m -
                                             b.satellites[i].signals[0].pseudorange_m));
    max_call_order = std::max(max_call_order, std::abs(c.satellites[i].signals[0].pseudorange_m -
                                                       d.satellites[i].signals[0].pseudorange_m));
  }
  EXPECT_LT(max_keyed, 1e-6);
  EXPECT_GT(max_call_order, 1e-3);
}

}  // namespace
}  // namespace coopnav::gnss
