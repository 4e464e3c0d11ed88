// Short versions of every paper case through the batch runner (the full
// reproduction is `coopnav paper`, a benchmark-sized run).
#include "coopnav/sim/batch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/paper.hpp"
#include "coopnav/sim/report.hpp"
#include "coopnav/sim/sensors.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::sim {
namespace {

std::string case_file(const std::string& name) {
  return std::string(COOPNAV_SCENARIO_DIR) + "/paper/" + name + ".yaml";
}

bool finite(const FilterErrors& e) {
  return e.acc_bias_mps2.rms.allFinite() && e.gyro_bias_radps.rms.allFinite() && e.att_deg.rms.allFinite() &&
         e.acc_bias_mps2.max.allFinite();
}

class PaperCaseTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PaperCaseTest, ShortRunFusesEveryDeputyAndStaysFinite) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(case_file(GetParam()));
  RunOptions opt;
  opt.duration_s = 15.0;
  const RunResult r = run_once(s, nav, 1, opt);
  EXPECT_TRUE(finite(r.coop));
  EXPECT_TRUE(finite(r.nocoop));
  // The case's rate per deputy for 15 s; the gate may reject a few.
  const double expected =
      std::floor(s.cooperative.rate_hz * 15.0 + 1e-9) * static_cast<double>(s.deputies().size());
  EXPECT_GE(static_cast<double>(r.coop.cooperative_fused), 0.9 * expected);
  EXPECT_EQ(r.nocoop.cooperative_fused, 0u);
  EXPECT_GE(r.coop.pseudorange_fused, 10u);
  EXPECT_GE(r.coop.magnetometer_fused, 100u);
  ASSERT_FALSE(r.coop_series.empty());
  EXPECT_NEAR(r.coop_series.back().t_s, 15.0, 0.11);
}

INSTANTIATE_TEST_SUITE_P(AllCases, PaperCaseTest, ::testing::ValuesIn(paper_case_names()),
                         [](const auto& info) { return info.param; });

TEST(Batch, CooperationDebiasesHeadingWithTwoDeputies) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(case_file("mu0_dchi70_r100"));
  RunOptions opt;
  opt.duration_s = 60.0;
  const MonteCarloResult mc = run_monte_carlo(s, nav, 2, opt);
  ASSERT_EQ(mc.runs.size(), 2u);
  // The magnetometer's 2 deg bias stays in the heading without deputies; with them it goes.
  EXPECT_LT(mc.coop.mean.att_deg.rms.x(), 0.3);
  EXPECT_GT(mc.nocoop.mean.att_deg.rms.x(), 0.8);
  EXPECT_LT(mc.coop.mean.att_deg.rms.x(), 0.25 * mc.nocoop.mean.att_deg.rms.x());
}

TEST(Batch, SameSeedSameResult) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(case_file("one_deputy_roll_axis"));
  RunOptions opt;
  opt.duration_s = 10.0;
  const RunResult a = run_once(s, nav, 5, opt), b = run_once(s, nav, 5, opt);
  EXPECT_EQ(a.coop.acc_bias_mps2.rms, b.coop.acc_bias_mps2.rms);
  EXPECT_EQ(a.coop.att_deg.max, b.coop.att_deg.max);
}

TEST(Report, WritesSummaryCsvAndTrajectories) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(case_file("mu0_dchi70_r100"));
  RunOptions opt;
  opt.duration_s = 8.0;
  const MonteCarloResult mc = run_monte_carlo(s, nav, 2, opt, 2);
  const auto dir = std::filesystem::temp_directory_path() / "coopnav_report_test";
  std::filesystem::remove_all(dir);
  write_batch_outputs(s, mc, opt, dir.string());
  std::ifstream in(dir / "summary.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string json = text.str();
  for (const char* key :
       {"\"scenario\": \"mu0_dchi70_r100\"", "\"runs\": 2", "\"coop\"", "\"nocoop\"", "\"acc_bias_mps2\"",
        "\"gyro_bias_radps\"", "\"att_deg\"", "\"paper\"", "\"consistency\"", "\"bias_anees\"",
        "\"attitude_anees\"", "\"cooperative_nis\"", "\"gnss_nis\"", "\"fraction_inside\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "runs" / "run_1_coop.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "runs" / "run_2_nocoop.csv"));
  // The first run's trajectories, for evo and rtkplot (their contents: services/common's tests).
  for (const char* f :
       {"run_1_coop.tum", "run_1_nocoop.tum", "run_1_truth.tum", "run_1_coop.pos", "run_1_nocoop.pos"})
    EXPECT_GT(std::filesystem::file_size(dir / "runs" / f), 1000u) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs" / "run_2_coop.tum"));
  std::ifstream csv(dir / "consistency.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header.rfind("t_s,coop_bias_anees,nocoop_bias_anees,bias_band_lower,bias_band_upper", 0), 0u);
  EXPECT_EQ(first.rfind("0.100,", 0), 0u) << first;
}

}  // namespace
}  // namespace coopnav::sim

namespace coopnav::sim {
namespace {

TEST(Batch, CdgnssFidelityFeedsEngineBaselinesToTheFilter) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(case_file("mu0_dchi70_r100"));
  RunOptions opt;
  opt.duration_s = 30.0;
  opt.fidelity = Fidelity::cdgnss;
  const RunResult r = run_once(s, nav, 3, opt);
  // L1 + L2 GPS, 100 m baselines: RTKLIB fixes within a few epochs and keeps the fix.
  EXPECT_GE(r.coop.cdgnss_fixed, 50u);
  EXPECT_LE(r.coop.cdgnss_dropped, 6u);
  EXPECT_GE(r.coop.cooperative_fused, r.coop.cdgnss_fixed - 2);
  EXPECT_TRUE(finite(r.coop));
  EXPECT_LT(r.coop.att_deg.rms.x(), 0.3);  // heading debiased as at measurement level
}

}  // namespace
}  // namespace coopnav::sim

namespace coopnav::sim {
namespace {

// Full chain: CDGNSS engine baselines and camera LOS from rendered frames through the detector.
TEST(Batch, FullFidelityFusesCameraDetections) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = load_scenario(case_file("mu0_dchi70_r100"));
  RunOptions opt;
  opt.duration_s = 20.0;
  opt.fidelity = Fidelity::full;
  const RunResult r = run_once(s, nav, 3, opt);
  // One frame per cooperative measurement with a baseline; nearly all deputies detected.
  EXPECT_EQ(r.coop.camera_frames, r.coop.cdgnss_fixed + r.coop.cdgnss_float);
  EXPECT_GE(r.coop.camera_measured, r.coop.camera_frames - 2);
  EXPECT_EQ(r.coop.camera_measured + r.coop.camera_missed, r.coop.camera_frames);
  // Sub-pixel detections; the LOS error is of the order of the IFOV (0.03 deg).
  EXPECT_GT(r.coop.camera_pixel_rms_px, 0.0);
  EXPECT_LT(r.coop.camera_pixel_rms_px, 0.6);
  EXPECT_LT(r.coop.camera_los_rms_deg, 0.03);
  EXPECT_GE(r.coop.cooperative_fused, r.coop.camera_measured - 2);
  EXPECT_TRUE(finite(r.coop));
  EXPECT_LT(r.coop.att_deg.rms.x(), 0.3);
}

}  // namespace
}  // namespace coopnav::sim
