#include "coopnav/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "coopnav/core/units.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("coopnav_scenario_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

std::string error_of(const std::string& text) {
  try {
    (void)load_scenario(write_temp("bad", text));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kMinimal = R"(
name: two_deputies
duration_s: 120
vehicles:
  - {id: chief, role: chief, path: {kind: line, speed_mps: 5, course_deg: 90, altitude_m: 20}}
  - {id: d1, role: deputy, path: {kind: formation, of: chief, range_m: 100, separation_deg: 70, slot: 0, slots: 2}}
  - {id: d2, role: deputy, path: {kind: formation, of: chief, range_m: 100, separation_deg: 70, slot: 1, slots: 2}}
)";

TEST(Scenario, LoadsVehiclesAndDefaults) {
  const Scenario s = load_scenario(write_temp("ok", kMinimal));
  EXPECT_EQ(s.name, "two_deputies");
  EXPECT_DOUBLE_EQ(s.duration_s, 120.0);
  EXPECT_EQ(s.deputies().size(), 2u);
  EXPECT_EQ(s.chief().id, "chief");
  EXPECT_DOUBLE_EQ(s.imu.grade.gyro_bias_repeatability_deg_per_h, 260.0);  // Table 1 default
  const Eigen::Vector3d r1 = s.deputies()[0]->path->at(10.0).r_ned_m - s.chief().path->at(10.0).r_ned_m;
  const Eigen::Vector3d r2 = s.deputies()[1]->path->at(10.0).r_ned_m - s.chief().path->at(10.0).r_ned_m;
  EXPECT_NEAR(r1.norm(), 100.0, 1e-9);
  EXPECT_NEAR(std::acos(r1.normalized().dot(r2.normalized())), 70.0 * kDeg_rad, 1e-9);
}

TEST(Scenario, ErrorsNameTheField) {
  EXPECT_NE(error_of("duration_s: 10\nvehicles: []\n").find("name: missing"), std::string::npos);
  EXPECT_NE(error_of("name: x\nduration_s: ten\nvehicles: []\n").find("duration_s: expected a number"),
            std::string::npos);
  EXPECT_NE(
      error_of("name: x\nvehicles:\n  - {id: c, role: pilot, path: {kind: line}}\n").find("vehicles[0].role"),
      std::string::npos);
  EXPECT_NE(error_of("name: x\nvehicles:\n  - {id: c, role: chief, path: {kind: spiral}}\n")
                .find("vehicles[0].path.kind"),
            std::string::npos);
  EXPECT_NE(error_of("name: x\nvehicles:\n  - {id: c, role: chief, path: {kind: formation, of: z}}\n")
                .find("unknown vehicle 'z'"),
            std::string::npos);
  EXPECT_NE(error_of("name: x\ncooperative: {cdgnss_sigma_ned_m: [1, 2]}\nvehicles:\n  - {id: c, role: "
                     "chief, path: {kind: line}}\n")
                .find("cooperative.cdgnss_sigma_ned_m"),
            std::string::npos);
  EXPECT_NE(error_of("name: [unclosed\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(
      error_of("name: x\nvehicles:\n  - {id: d, role: deputy, path: {kind: line}}\n").find("exactly one"),
      std::string::npos);
}

TEST(Scenario, FilterOptionsDefaultOffAndParse) {
  EXPECT_FALSE(load_scenario(write_temp("ok", kMinimal)).filter.inflate_correlated_cooperative_errors);
  const Scenario on = load_scenario(write_temp(
      "filter_on", std::string(kMinimal) + "filter: {inflate_correlated_cooperative_errors: true}\n"));
  EXPECT_TRUE(on.filter.inflate_correlated_cooperative_errors);
  EXPECT_NE(error_of(std::string(kMinimal) + "filter: {inflate_correlated_cooperative_errors: maybe}\n")
                .find("filter.inflate_correlated_cooperative_errors: expected true or false"),
            std::string::npos);
}

TEST(Scenario, FormationSlotsAndDeputyWindows) {
  constexpr const char* kJoinLeave = R"(
name: join_leave
duration_s: 120
vehicles:
  - {id: chief, role: chief, path: {kind: line, speed_mps: 5, course_deg: 90, altitude_m: 20}}
  - {id: d1, role: deputy, leave_s: 60, path: {kind: formation, of: chief, separation_deg: 60, slot: 0, slots: 5}}
  - {id: d2, role: deputy, join_s: 30, leave_s: 90, path: {kind: formation, of: chief, separation_deg: 60, slot: 4, slots: 5}}
  - {id: d3, role: deputy, join_s: 45, path: {kind: formation, of: chief, separation_deg: 60, slot: 2, slots: 5}}
)";
  const Scenario s = load_scenario(write_temp("join_leave", kJoinLeave));
  const auto d = s.deputies();
  ASSERT_EQ(d.size(), 3u);
  const Eigen::Vector3d r1 = d[0]->path->at(0.0).r_ned_m - s.chief().path->at(0.0).r_ned_m;
  const Eigen::Vector3d r2 = d[1]->path->at(0.0).r_ned_m - s.chief().path->at(0.0).r_ned_m;
  EXPECT_NEAR(std::acos(r1.normalized().dot(r2.normalized())), 60.0 * kDeg_rad, 1e-9);  // outermost of 5
  EXPECT_TRUE(s.chief().present_at(0.0));
  EXPECT_TRUE(s.chief().present_at(1e9));
  EXPECT_TRUE(d[0]->present_at(0.0));
  EXPECT_TRUE(d[0]->present_at(59.0));
  EXPECT_FALSE(d[0]->present_at(60.0));  // [join_s, leave_s)
  EXPECT_FALSE(d[1]->present_at(29.0));
  EXPECT_TRUE(d[1]->present_at(30.0 - 1e-9));  // an epoch on the grid, summed in floating point
  EXPECT_FALSE(d[1]->present_at(90.0 - 1e-9));
  EXPECT_TRUE(d[2]->present_at(120.0));
  EXPECT_FALSE(d[2]->present_at(44.0));

  const std::string chief_line = "  - {id: c, role: chief, path: {kind: line}}\n";
  EXPECT_NE(error_of("name: x\nvehicles:\n" + chief_line +
                     "  - {id: d, path: {kind: formation, of: c, slot: 0, slots: 65}}\n")
                .find("vehicles[1].path.slots: must be in [1, 64]"),
            std::string::npos);
  EXPECT_NE(error_of("name: x\nvehicles:\n" + chief_line +
                     "  - {id: d, path: {kind: formation, of: c, slot: 3, slots: 3}}\n")
                .find("vehicles[1].path.slot"),
            std::string::npos);
  EXPECT_NE(error_of("name: x\nvehicles:\n" + chief_line +
                     "  - {id: d, join_s: 50, leave_s: 40, path: {kind: line}}\n")
                .find("vehicles[1].leave_s: must be > join_s"),
            std::string::npos);
  EXPECT_NE(error_of("name: x\nvehicles:\n" + chief_line + "  - {id: d, join_s: -1, path: {kind: line}}\n")
                .find("vehicles[1].join_s: must be >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("name: x\nvehicles:\n  - {id: c, role: chief, join_s: 5, path: {kind: line}}\n")
                .find("vehicles[0].join_s: only a deputy"),
            std::string::npos);
}

TEST(Scenario, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(COOPNAV_SCENARIO_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const Scenario s = load_scenario(entry.path().string());
    EXPECT_FALSE(s.name.empty());
    EXPECT_GE(s.deputies().size(), 1u);
    ++count;
  }
  EXPECT_GE(count, 12);  // the paper's cases
}

}  // namespace
}  // namespace coopnav::sim
