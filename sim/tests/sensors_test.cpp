#include "coopnav/sim/sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;

Scenario short_scenario(const std::string& extra_cooperative = "") {
  const auto path = std::filesystem::temp_directory_path() / "coopnav_sensors_test.yaml";
  std::ofstream(path) << R"(
name: sensors
duration_s: 6
start: {gps_week: 1590, tow_s: 381600}
cooperative: {rate_hz: 5, camera_lever_arm_b_m: [0, 0, 0])" +
                             extra_cooperative + R"(}
vehicles:
  - {id: chief, role: chief, path: {kind: line, speed_mps: 5, course_deg: 90, altitude_m: 20}}
  - {id: ahead, role: deputy, path: {kind: offset, of: chief, offset_ned_m: [0, 100, 0]}}
)" +
                             (extra_cooperative.empty()
                                  ? ""
                                  : "  - {id: right, role: deputy, path: {kind: offset, of: chief, "
                                    "offset_ned_m: [-100, 0, 0]}}\n");
  return load_scenario(path.string());
}

TEST(Sensors, StreamsHaveTheScenarioRatesAndAreDeterministic) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario s = short_scenario();
  const SensorStreams a = simulate_chief_sensors(s, nav, 7), b = simulate_chief_sensors(s, nav, 7);
  const SensorStreams c = simulate_chief_sensors(s, nav, 8);
  EXPECT_EQ(a.imu.size(), 1200u);
  EXPECT_EQ(a.heading.size(), 60u);
  EXPECT_EQ(a.gnss.size(), 6u);
  EXPECT_EQ(a.cooperative.size(), 30u);
  EXPECT_EQ(a.imu.back().specific_force_b_mps2, b.imu.back().specific_force_b_mps2);
  EXPECT_NE(a.imu.back().specific_force_b_mps2, c.imu.back().specific_force_b_mps2);
  for (const auto& epoch : a.gnss) {
    EXPECT_GE(epoch.satellites.size(), 6u);  // a full 2010 GPS constellation above 10 deg
    for (const auto& p : epoch.satellites) {
      EXPECT_GE(p.elevation_rad, 10.0 * kDeg_rad);
      EXPECT_GT(p.pseudorange_m, 1.9e7);
    }
  }
}

TEST(Sensors, DeputyStraightAheadIsOnTheBoresight) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const SensorStreams a = simulate_chief_sensors(short_scenario(), nav, 3);
  double sum_az = 0.0, sum_el = 0.0;
  for (const auto& m : a.cooperative) {
    EXPECT_NEAR(m.true_r_sd_ned_m.y(), 100.0, 0.01);
    EXPECT_NEAR(m.az_rad, 0.0, 5 * 0.03 * kDeg_rad);
    sum_az += m.az_rad;
    sum_el += m.el_rad;
  }
  EXPECT_NEAR(sum_az / a.cooperative.size(), 0.0, 0.03 * kDeg_rad);
  EXPECT_NEAR(sum_el / a.cooperative.size(), 0.0, 0.03 * kDeg_rad);
}

// Moving-base CDGNSS: with the whole error on the chief antenna both baselines of an epoch carry
// the same error; with none on it they are independent.
TEST(Sensors, ChiefAntennaShareMakesBaselineErrorsCommon) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  auto max_difference = [&](const std::string& share) {
    const Scenario s = short_scenario(
        ", cdgnss_chief_variance_share: " + share +
        ", cdgnss_sigma_ned_m: [0.02, 0.02, 0.04], cdgnss_correlated_sigma_ned_m: [0.03, 0.03, 0.1]");
    const SensorStreams a = simulate_chief_sensors(s, nav, 3);
    std::map<double, std::vector<Eigen::Vector3d>> errors;
    for (const auto& m : a.cooperative) errors[m.t_s].push_back(m.r_sd_ned_m - m.true_r_sd_ned_m);
    double worst = 0.0;
    for (const auto& [t, e] : errors) {
      EXPECT_EQ(e.size(), 2u);
      worst = std::max(worst, (e[0] - e[1]).norm());
    }
    return worst;
  };
  EXPECT_LT(max_difference("1.0"), 1e-9);
  EXPECT_GT(max_difference("0.0"), 0.01);
}

// Boresight calibration error: the drawn angles show up in the LOS of each deputy as the small
// rotation predicts (deputy ahead on the CRF x axis: az -e3, el -e2; deputy right on the y axis:
// az -e3, el +e1), every other draw stays the same, and a zero sigma gives the nominal camera.
TEST(Sensors, CameraMisalignmentRotatesTheLosByTheDrawnAngles) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  const Scenario nominal = short_scenario(", camera_misalignment_sigma_deg: 0");
  const Scenario misaligned = short_scenario(", camera_misalignment_sigma_deg: 0.05");
  const SensorStreams a = simulate_chief_sensors(nominal, nav, 5),
                      b = simulate_chief_sensors(misaligned, nav, 5);
  EXPECT_EQ(a.true_camera_misalignment_c_rad, Eigen::Vector3d::Zero());
  EXPECT_TRUE(a.true_C_bc.isApprox(camera_C_bc(nominal.cooperative), 1e-15));
  const Eigen::Vector3d e = b.true_camera_misalignment_c_rad;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(std::abs(e[i]), 1e-7) << i;
    EXPECT_LT(std::abs(e[i]), 5 * 0.05 * kDeg_rad) << i;
  }
  EXPECT_EQ(b.true_camera_misalignment_c_rad,
            simulate_chief_sensors(misaligned, nav, 5).true_camera_misalignment_c_rad);
  EXPECT_NE(b.true_camera_misalignment_c_rad,
            simulate_chief_sensors(misaligned, nav, 6).true_camera_misalignment_c_rad);
  ASSERT_EQ(a.cooperative.size(), b.cooperative.size());
  ASSERT_EQ(a.cooperative.size(), 60u);
  constexpr double kSecondOrder_rad = 3e-6;  // |e|^2 of a 0.05 deg draw, and more
  for (std::size_t k = 0; k < a.cooperative.size(); ++k) {
    const auto& ma = a.cooperative[k];
    const auto& mb = b.cooperative[k];
    ASSERT_EQ(ma.deputy_id, mb.deputy_id);
    EXPECT_EQ(ma.r_sd_ned_m, mb.r_sd_ned_m);  // the CDGNSS draws do not move
    EXPECT_NEAR(mb.az_rad - ma.az_rad, -e.z(), kSecondOrder_rad);
    EXPECT_NEAR(mb.el_rad - ma.el_rad, ma.deputy_id == "ahead" ? -e.y() : e.x(), kSecondOrder_rad);
  }
  EXPECT_EQ(a.imu.back().specific_force_b_mps2, b.imu.back().specific_force_b_mps2);
}

TEST(Sensors, DeputyWindowsRemoveMeasurementsAndChangeNoOtherDraw) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/brdc1820.10n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB broadcast navigation file brdc1820.10n");
  const auto nav = gnss::NavigationData::from_rinex(nav_path->string());
  // GIVEN two deputies with correlated errors, always present, and the same with windows
  const Scenario always = short_scenario(
      ", camera_correlated_sigma_deg: 0.03, cdgnss_correlated_sigma_ned_m: [0.03, 0.03, 0.05]");
  Scenario windows = always;
  windows.vehicles[1].join_s = 2.0;
  windows.vehicles[1].leave_s = 4.0;
  windows.vehicles[2].join_s = 3.0;
  // WHEN both are simulated with one seed
  const SensorStreams a = simulate_chief_sensors(always, nav, 3), w = simulate_chief_sensors(windows, nav, 3);
  // THEN the windows keep only their epochs ([2, 4) s and [3, 6] s at 5 Hz: 10 + 16) ...
  EXPECT_EQ(a.cooperative.size(), 60u);
  ASSERT_EQ(w.cooperative.size(), 26u);
  std::map<std::string, const VehicleSpec*> by_id;
  for (const auto* d : windows.deputies()) by_id[d->id] = d;
  std::size_t k = 0;
  for (const CooperativeMeasurement& m : a.cooperative) {
    if (!by_id.at(m.deputy_id)->present_at(m.t_s)) continue;
    // ... and every kept measurement is the always-present one, draw for draw
    ASSERT_LT(k, w.cooperative.size());
    const CooperativeMeasurement& n = w.cooperative[k++];
    EXPECT_EQ(n.deputy_id, m.deputy_id);
    EXPECT_EQ(n.t_s, m.t_s);
    EXPECT_EQ(n.az_rad, m.az_rad);
    EXPECT_EQ(n.el_rad, m.el_rad);
    EXPECT_EQ(n.r_sd_ned_m, m.r_sd_ned_m);
  }
  EXPECT_EQ(k, w.cooperative.size());
  for (const CooperativeMeasurement& m : w.cooperative) {
    EXPECT_TRUE(by_id.at(m.deputy_id)->present_at(m.t_s)) << m.deputy_id << " at " << m.t_s;
    EXPECT_GE(m.t_s, by_id.at(m.deputy_id)->join_s - 1e-6);
    EXPECT_LT(m.t_s, by_id.at(m.deputy_id)->leave_s - 1e-6);
  }
  EXPECT_EQ(w.imu.back().specific_force_b_mps2, a.imu.back().specific_force_b_mps2);
  EXPECT_EQ(w.gnss.back().satellites.front().pseudorange_m, a.gnss.back().satellites.front().pseudorange_m);
}

}  // namespace
}  // namespace coopnav::sim
