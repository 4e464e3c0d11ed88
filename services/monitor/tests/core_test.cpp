// The monitor's core without a bus (GIVEN/WHEN/THEN): its bounds, names and JSON escaping, and
// what a vehicle's last status writer leaving means for its services.
#include "coopnav/services/monitor/core.hpp"

#include <gtest/gtest.h>

#include <string>

#include "coopnav/services/monitor/report.hpp"

namespace coopnav::monitor_service {
namespace {

constexpr std::int64_t kT0_ns = 1'300'000'000'000'000'000;

SampleInfo at(std::string_view vehicle, std::int64_t t_ns, std::uint64_t seq, std::string_view subject = "") {
  return SampleInfo{vehicle, subject, seq, t_ns, t_ns};
}

CoreConfig config() {
  CoreConfig c;
  c.t0_gps_ns = kT0_ns;
  return c;
}

TEST(MonitorCore, VehiclesDeputiesAndNamesBeyondTheBoundsAreRefusedWithoutGrowingTheView) {
  // GIVEN a monitor bounded to 3 vehicles and 4 deputies per chief
  CoreConfig c = config();
  c.max_vehicles = 3;
  c.max_deputies = 4;
  MonitorCore core(c);
  // WHEN 10 vehicles send a fix, names carry control characters or run long, and the chief
  // reports baselines to 10 deputies
  for (int i = 0; i < 10; ++i)
    core.add_fix(at("v" + std::to_string(i), kT0_ns + i + 1, 1), FixInput{FixStatus::single});
  EXPECT_FALSE(core.add_fix(at("bad\nname", kT0_ns + 20, 1), {}));
  EXPECT_FALSE(core.add_baseline(at("v0", kT0_ns + 30, 2, "d"), std::string(1000, 'x')));
  for (int d = 0; d < 10; ++d)
    core.add_baseline(at("v0", kT0_ns + 40 + d, 3 + d, "d" + std::to_string(d)), "d" + std::to_string(d));
  // THEN the view holds 3 vehicles and 4 deputies, and every refusal is counted by reason
  EXPECT_EQ(core.vehicles().size(), 3u);
  const ReasonCounts r = core.rejections();
  EXPECT_EQ(r.of("monitor.too_many_vehicles"), 7u);
  EXPECT_EQ(r.of("monitor.bad_name"), 2u);
  EXPECT_EQ(r.of("monitor.too_many_deputies"), 6u);
  EXPECT_EQ(core.vehicles().at("v0").baselines.size(), 4u);
  EXPECT_EQ(core.vehicles().at("v0").role, "chief");
}

TEST(MonitorCore, JsonLinesEscapeQuotesBackslashesAndKeepTheOldNavFields) {
  // GIVEN a nav/state naming a deputy with a quote and a backslash
  MonitorCore core(config());
  NavInput n;
  n.t_gps_ns = kT0_ns + 1'500'000'000;
  n.deputies_used = {"de\"p\\1"};
  n.error_variances.assign(17, 1e-6);
  n.fused = {{"de\"p\\1", 4}};
  n.not_fused = {{"bus/unparsable", 2}};
  ASSERT_TRUE(core.add_nav(at("chief", n.t_gps_ns, 1), n));
  // WHEN it is written as a JSON line
  const auto reports = core.step(n.t_gps_ns);
  ASSERT_EQ(reports.size(), 2u);  // its service (the estimator) alive, then the nav/state
  ASSERT_TRUE(std::holds_alternative<NavReport>(reports[1]));
  EXPECT_NE(json_line(reports[0], core)
                .find("{\"event\":\"service\",\"vehicle\":\"chief\",\"service\":\"estimator\","
                      "\"change\":\"joined\",\"reason\":\"none\",\"t_s\":1.500}"),
            std::string::npos)
      << json_line(reports[0], core);
  const std::string line = json_line(reports[1], core);
  // THEN the name is escaped and the fields of earlier monitors are there, in their format
  EXPECT_NE(line.find("\"deputies_used\":[\"de\\\"p\\\\1\"],\"n_deputies\":1"), std::string::npos) << line;
  EXPECT_NE(line.find("{\"event\":\"nav\",\"vehicle\":\"chief\",\"t_s\":1.500,"), std::string::npos) << line;
  EXPECT_NE(line.find("\"att_sigma_deg\":[0.0573,0.0573,0.0573],\"acc_bias_sigma_mps2\":1.000e-03"),
            std::string::npos)
      << line;
  EXPECT_NE(
      line.find("\"imu_samples\":0,\"fused\":{\"de\\\"p\\\\1\":4},\"not_fused\":{\"bus/unparsable\":2}"),
      std::string::npos)
      << line;
}

TEST(MonitorCore, WhenAVehiclesLastStatusWriterGoesItsStatusOnlyServicesLeaveAndItsDataServicesStay) {
  // GIVEN a deputy whose gnss service sends status and gnss/fix, and whose vision sends status only
  MonitorCore core(config());
  StatusInput st;
  st.state = ServiceState::running;
  core.add_status(at("deputy1", kT0_ns + 1, 1, "gnss"), st);
  core.add_status(at("deputy1", kT0_ns + 2, 1, "vision"), st);
  core.add_fix(at("deputy1", kT0_ns + 3, 1), FixInput{FixStatus::fixed});
  core.step(kT0_ns + 10);
  // WHEN vehicle/status reports the deputy's last status writer lost
  core.add_peer(PeerInput{"deputy1", Stream::status, "coopnav/vehicle/status", false,
                          LeaveReason::liveliness_lost, kT0_ns + 20});
  const auto reports = core.step(kT0_ns + 30);
  // THEN vision left with that reason; gnss stays alive on its gnss/fix until that stream goes
  ASSERT_EQ(reports.size(), 1u);
  const auto* left = std::get_if<ServiceReport>(&reports[0]);
  ASSERT_NE(left, nullptr);
  EXPECT_EQ(left->service, "vision");
  EXPECT_EQ(left->reason, LeaveReason::liveliness_lost);
  EXPECT_TRUE(core.vehicles().at("deputy1").services.at("gnss").alive);
  core.add_peer(
      PeerInput{"deputy1", Stream::fix, "coopnav/gnss/fix", false, LeaveReason::data_timeout, kT0_ns + 40});
  EXPECT_FALSE(core.vehicles().at("deputy1").services.at("gnss").alive);
  EXPECT_EQ(core.vehicles().at("deputy1").services.at("gnss").left_reason, LeaveReason::data_timeout);
}

TEST(MonitorCore, ATimeFromAMessageFarFromT0IsConvertedWithoutOverflow) {
  // GIVEN a monitor started at t0 = 1.3e18 ns, and times a vehicle/status may carry as phase_since
  MonitorCore core(config());
  core.start(kT0_ns);
  // WHEN they are turned into seconds since t0 (INT64_MIN - t0 overflows int64)
  // THEN the results are the true differences
  EXPECT_DOUBLE_EQ(core.seconds_since_t0(kT0_ns + 2'500'000'000), 2.5);
  EXPECT_NEAR(core.seconds_since_t0(INT64_MIN), (-9.223372036854775808e18 - 1.3e18) * 1e-9, 1.0);
  EXPECT_NEAR(core.seconds_since_t0(INT64_MAX), (9.223372036854775807e18 - 1.3e18) * 1e-9, 1.0);
}

}  // namespace
}  // namespace coopnav::monitor_service

namespace coopnav::monitor_service {
namespace {

TEST(MonitorCore, AServiceWhoseHeartbeatStopsLeavesAfterTwoPeriodsWhileItsVehicleStillWrites) {
  // GIVEN the chief's sensors and estimator, each sending its status with a 0.5 s heartbeat
  CoreConfig c = config();
  c.min_heartbeat_timeout_ns = 200'000'000;
  MonitorCore core(c);
  StatusInput st;
  st.state = ServiceState::running;
  st.heartbeat_period_ns = 500'000'000;
  std::uint64_t seq = 0;
  auto beat = [&](std::string_view service, std::int64_t t_ns) {
    ASSERT_TRUE(core.add_status(at("chief", t_ns, ++seq, service), st));
  };
  for (int i = 1; i <= 4; ++i) {
    beat("sensors", kT0_ns + i * 500'000'000LL);
    beat("estimator", kT0_ns + i * 500'000'000LL);
  }
  (void)core.step(kT0_ns + 2'000'000'000);
  // WHEN sensors falls silent at 2 s and the estimator keeps beating
  for (int i = 5; i <= 8; ++i) beat("estimator", kT0_ns + i * 500'000'000LL);
  const std::vector<Report> before = core.step(kT0_ns + 2'900'000'000);
  const std::vector<Report> after = core.step(kT0_ns + 3'100'000'000);
  // THEN sensors is alive up to two periods after its last status and leaves just after, with
  // the reason; the estimator stays
  for (const Report& r : before) EXPECT_FALSE(std::holds_alternative<ServiceReport>(r));
  ASSERT_EQ(after.size(), 1u);
  const auto& left = std::get<ServiceReport>(after[0]);
  EXPECT_EQ(left.service, "sensors");
  EXPECT_FALSE(left.alive);
  EXPECT_EQ(left.reason, LeaveReason::status_timeout);
  EXPECT_FALSE(core.vehicles().at("chief").services.at("sensors").alive);
  EXPECT_TRUE(core.vehicles().at("chief").services.at("estimator").alive);
  EXPECT_EQ(core.vehicles().at("chief").services.at("estimator").heartbeat_period_ns, 500'000'000);
  // A status without a period falls back on status_timeout_ns (5 s).
  st.heartbeat_period_ns = 0;
  beat("vision", kT0_ns + 4'000'000'000LL);
  EXPECT_TRUE(core.step(kT0_ns + 8'500'000'000LL).size() >= 1u);  // the estimator's own timeout
  EXPECT_TRUE(core.vehicles().at("chief").services.at("vision").alive);
  (void)core.step(kT0_ns + 9'100'000'000LL);
  EXPECT_FALSE(core.vehicles().at("chief").services.at("vision").alive);
}

}  // namespace
}  // namespace coopnav::monitor_service
