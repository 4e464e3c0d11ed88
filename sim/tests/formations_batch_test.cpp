// N-deputy formations and deputies joining and leaving, through the batch runner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::sim {
namespace {

std::string formation_file(const std::string& name) {
  return std::string(COOPNAV_SCENARIO_DIR) + "/formations/" + name + ".yaml";
}

// Cooperative epochs k / rate of the run inside each deputy's window.
std::map<std::string, int> epochs_in_window(const Scenario& s) {
  std::map<std::string, int> n;
  const double dt = 1.0 / s.cooperative.rate_hz;
  for (const VehicleSpec* d : s.deputies()) {
    n[d->id] = 0;
    for (double t = dt; t <= s.duration_s + 1e-9; t += dt) n[d->id] += d->present_at(t) ? 1 : 0;
  }
  return n;
}

TEST(JoinLeave, NoCooperativeUpdateFromADeputyOutsideItsWindow) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  // GIVEN three deputies that join and leave (1, 2, 3, 2, then 1 in view over 300 s)
  const Scenario s = load_scenario(formation_file("mu0_dchi70_r100_join_leave"));
  ASSERT_EQ(s.deputies().size(), 3u);
  std::map<std::string, const VehicleSpec*> deputy;
  for (const VehicleSpec* d : s.deputies()) deputy[d->id] = d;
  ASSERT_GT(deputy.at("deputy2")->join_s, 0.0);
  ASSERT_TRUE(std::isfinite(deputy.at("deputy2")->leave_s));

  // WHEN the batch runner runs it, keeping the cooperative core's nav outputs
  RunOptions opt;
  opt.record_nav = true;
  const RunResult r = run_once(s, nav, s.seed, opt);

  // THEN every nav output names only deputies inside their window (its list is of the latest
  // cooperative epoch, at most one interval old) ...
  const std::int64_t t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  const double interval_s = 1.0 / s.cooperative.rate_hz;
  std::map<std::string, int> listed;
  for (const auto& out : r.coop_nav) {
    const double t_s = static_cast<double>(out.t_gps_ns - t0_ns) * 1e-9;
    for (const std::string& id : out.deputies_used) {
      const VehicleSpec* d = deputy.at(id);
      EXPECT_GE(t_s, d->join_s) << id << " used at t = " << t_s;
      EXPECT_LT(t_s, d->leave_s + interval_s + 1e-6) << id << " used at t = " << t_s;
      ++listed[id];
    }
  }
  // ... each deputy is used throughout its window (nav/state at 2 Hz) ...
  const auto windows = epochs_in_window(s);
  for (const auto& [id, epochs] : windows) {
    SCOPED_TRACE(id);
    EXPECT_GE(listed[id], static_cast<int>(0.9 * 2 * epochs));
  }
  // ... and the filter fused no more cooperative measurements than the windows hold.
  int total = 0;
  for (const auto& [id, epochs] : windows) total += epochs;
  EXPECT_EQ(total, 179 + 180 + 181);
  EXPECT_LE(r.coop.cooperative_fused, static_cast<std::uint64_t>(total));
  EXPECT_GE(r.coop.cooperative_fused, static_cast<std::uint64_t>(0.95 * total));
  EXPECT_EQ(r.nocoop.cooperative_fused, 0u);
}

TEST(JoinLeave, MonteCarloOfTheJoinLeaveScenarioRuns) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(formation_file("mu0_dchi70_r100_join_leave"));
  const MonteCarloResult mc = run_monte_carlo(s, nav, 2, RunOptions{}, 2);
  ASSERT_EQ(mc.runs.size(), 2u);
  for (const RunResult& r : mc.runs) {
    EXPECT_TRUE(r.coop.acc_bias_mps2.rms.allFinite());
    EXPECT_TRUE(r.coop.att_deg.rms.allFinite());
    EXPECT_GE(r.coop.cooperative_fused, 500u);
    ASSERT_FALSE(r.coop_series.empty());
    EXPECT_NEAR(r.coop_series.back().t_s, s.duration_s, 0.11);
  }
  // The magnetometer's 2 deg heading bias goes with one deputy or three, as with two.
  EXPECT_LT(mc.coop.mean.att_deg.rms.x(), 0.25 * mc.nocoop.mean.att_deg.rms.x());
  // Consistency over the runs, at every row of the series: the ANEES at the end is the mean of
  // the runs' final bias NEES (computed apart at the end of each run), and NIS comes from every
  // fused row of each source.
  for (const Aggregate* a : {&mc.coop, &mc.nocoop}) {
    const ConsistencySummary& c = a->consistency;
    EXPECT_EQ(c.bias.t_s.size(), mc.runs.front().coop_series.size());
    EXPECT_EQ(c.attitude.anees.size(), mc.runs.front().coop_series.size());
    const bool coop = a == &mc.coop;
    double last = 0.0;
    for (const RunResult& r : mc.runs)
      last += (coop ? r.coop_consistency : r.nocoop_consistency).back().nees_bias;
    EXPECT_NEAR(c.bias.final_anees, last / 2.0, 1e-12 * last);
    EXPECT_NEAR(c.bias.final_anees, a->mean.final_nees, 0.05 * a->mean.final_nees);
    EXPECT_DOUBLE_EQ(c.from_s, s.rms_from_s);
    EXPECT_TRUE(std::isfinite(c.attitude.final_anees));
    EXPECT_GT(c.gnss.rows, 2u * 200u * 5u);  // 2 runs, 240 epochs from 60 s, 5 or more satellites
    EXPECT_GT(c.gnss.per_row, 0.0);
  }
  std::uint64_t coop_rows = 0;
  for (const RunResult& r : mc.runs)
    for (const ConsistencySample& c : r.coop_consistency)
      if (c.t_s + 1e-9 >= s.rms_from_s) coop_rows += static_cast<std::uint64_t>(c.rows_cooperative);
  EXPECT_EQ(mc.coop.consistency.cooperative.rows, coop_rows);
  EXPECT_GT(coop_rows, 2u * 2u * 400u);  // about 480 pairs of rows a run from 60 s
  EXPECT_GT(mc.coop.consistency.cooperative.per_row, 0.0);
  EXPECT_EQ(mc.nocoop.consistency.cooperative.rows, 0u);
}

TEST(Formations, EveryDeputyOfThe3_4And8DeputyFormationsIsFused) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  for (const int n : {3, 4, 8}) {
    SCOPED_TRACE(n);
    const Scenario s = load_scenario(formation_file("mu0_dchi70_r100_" + std::to_string(n) + "deputies"));
    ASSERT_EQ(s.deputies().size(), static_cast<std::size_t>(n));
    RunOptions opt;
    opt.duration_s = 20.0;
    opt.record_nav = true;
    const RunResult r = run_once(s, nav, 1, opt);
    EXPECT_GE(static_cast<double>(r.coop.cooperative_fused), 0.9 * 20 * n);
    std::size_t most = 0;
    for (const auto& out : r.coop_nav) most = std::max(most, out.deputies_used.size());
    EXPECT_EQ(most, static_cast<std::size_t>(n));
  }
}

}  // namespace
}  // namespace coopnav::sim
