// The web station's feed on the in-process bus and a step clock (GIVEN/WHEN/THEN): a chief
// (gnss with CDGNSS, vision, estimator, sensors' truth) and two deputies; what the page gets
// of them: the vehicles table, the formation, the biases with their sigmas and errors, join and
// leave events and the alarms, every message strict JSON.
#include "coopnav/services/monitor/station.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "monitor_on_the_bus.hpp"

namespace coopnav::monitor_service {
namespace {

using namespace on_the_bus;
using json = nlohmann::json;

constexpr double kAccBias_mps2 = 0.02, kAccTruth_mps2 = 0.015, kGyroBias_radps = 1e-4;

// The chief's four services and the deputies' gnss, publishing at 10 Hz, statuses at 1 Hz.
struct Swarm {
  explicit Swarm(const bus::StepClock& clock)
      : gnss(clock, "chief", "gnss"),
        vision(clock, "chief", "vision"),
        estimator(clock, "chief", "estimator"),
        sensors(clock, "chief", "sensors"),
        fix(gnss.bus, bus::topic::gnss_fix),
        baseline(gnss.bus, bus::topic::cdgnss_baseline),
        los(vision.bus, bus::topic::vision_los),
        nav(estimator.bus, bus::topic::nav_state),
        truth(sensors.bus, bus::topic::sim_truth) {
    for (const char* d : {"deputy1", "deputy2"}) {
      deputies.push_back(std::make_unique<Service>(clock, d, "gnss"));
      deputy_fix.push_back(
          std::make_unique<bus::Publisher<v1::GnssFix>>(deputies.back()->bus, bus::topic::gnss_fix));
    }
    vision.rejections = {{"vision.low_score", 3}};
  }

  void step(std::int64_t t) {
    v1::GnssFix f;
    f.mutable_header()->set_t_gps_ns(t);
    f.set_status(v1::FIX_STATUS_SINGLE);
    fix.publish(f);
    for (std::size_t i = 0; i < deputies.size(); ++i)
      if (deputy_fix[i]) deputy_fix[i]->publish(f);
    for (std::size_t i = 0; i < deputies.size(); ++i) {
      if (!deputy_fix[i]) continue;  // gone: the chief pairs no more epochs of it
      const std::string d = "deputy" + std::to_string(i + 1);
      v1::CdgnssBaseline b;
      b.mutable_header()->set_t_gps_ns(t);
      b.set_deputy(d);
      b.mutable_r_sd_ned_m()->set_x(i == 0 ? 100.0 : 0.0);
      b.mutable_r_sd_ned_m()->set_y(i == 0 ? 0.0 : 100.0);
      b.mutable_r_sd_ned_m()->set_z(-2.0);
      for (const double u : {1e-4, 0.0, 0.0, 4e-4, 0.0, 9e-4}) b.mutable_r_sd_cov_ned_m2()->add_upper(u);
      b.set_status(i == 0 && deputy1_float ? v1::FIX_STATUS_FLOAT : v1::FIX_STATUS_FIXED);
      b.set_fix_ratio(0.95);
      b.set_age_of_differential_s(0.1);
      baseline.publish(b, d);
      v1::VisionLos l;
      l.mutable_header()->set_t_gps_ns(t);
      l.set_deputy(d);
      los.publish(l, d);
    }
    v1::NavState n = nav_message(t, {"deputy1", "deputy2"});
    n.set_mode(v1::NAV_MODE_NAVIGATING);
    n.mutable_accel_bias_b_mps2()->set_x(kAccBias_mps2);
    n.mutable_gyro_bias_b_radps()->set_z(kGyroBias_radps);
    n.mutable_error_covariance()->set_values(9, 4e-6);  // sigma of the x accelerometer bias: 2 mm/s^2
    if (short_covariance) n.mutable_error_covariance()->clear_values();
    nav.publish(n);
    v1::SimTruth tr;
    tr.mutable_header()->set_t_gps_ns(t);
    tr.mutable_attitude()->set_heading_rad(0.5);
    tr.mutable_accel_bias_b_mps2()->set_x(kAccTruth_mps2);
    truth.publish(tr);
    if ((t - kStart_ns) % 1'000'000'000 == 0) {
      for (Service* s : {&gnss, &vision, &sensors}) s->publish_status(t);
      estimator.publish_status(t, estimator_phase);
      for (std::size_t i = 0; i < deputies.size(); ++i)
        if (deputy_fix[i]) deputies[i]->publish_status(t);
    }
  }

  Service gnss, vision, estimator, sensors;
  std::vector<std::unique_ptr<Service>> deputies;
  bus::Publisher<v1::GnssFix> fix;
  std::vector<std::unique_ptr<bus::Publisher<v1::GnssFix>>> deputy_fix;
  bus::Publisher<v1::CdgnssBaseline> baseline;
  bus::Publisher<v1::VisionLos> los;
  bus::Publisher<v1::NavState> nav;
  bus::Publisher<v1::SimTruth> truth;
  bool deputy1_float = false, short_covariance = false;
  std::string estimator_phase = "navigating";
};

class StationFeedOnTheBus : public MonitorOnTheBus {
 protected:
  void SetUp() override { start_monitor(true); }
  // Steps the swarm and the monitor for `seconds`, the feed after every poll as the command does.
  void fly(double seconds) {
    const std::int64_t end_ns = clock.now_gps_ns() + static_cast<std::int64_t>(seconds * 1e9);
    while (clock.now_gps_ns() < end_ns) {
      clock.advance_by(kStep_ns);
      swarm.step(clock.now_gps_ns());
      bus::inproc::check_deadlines(kDomain);
      const std::vector<Report> polled = node->poll(clock.now_gps_ns());
      node->inspect([&](const MonitorCore& c) {
        for (const std::string& m : feed.update(polled, c, clock.now_gps_ns())) {
          // Strict: a NaN or Inf would not parse.
          messages.push_back(json::parse(m));
        }
      });
    }
  }
  std::vector<json> of_type(const std::string& type) const {
    std::vector<json> out;
    for (const json& m : messages)
      if (m["type"] == type) out.push_back(m);
    return out;
  }
  json last_snapshot() const { return of_type("snapshot").back(); }
  static std::optional<json> find(const json& list, const std::string& key, const std::string& value) {
    for (const json& e : list)
      if (e[key] == value) return e;
    return std::nullopt;
  }
  std::optional<json> alarm(const std::string& kind, const std::string& vehicle, bool active) const {
    for (const json& a : of_type("alarm"))
      if (a["kind"] == kind && a["vehicle"] == vehicle && a["active"] == active) return a;
    return std::nullopt;
  }

  Swarm swarm{clock};
  StationFeed feed;
  std::vector<json> messages;
};

TEST_F(StationFeedOnTheBus, TheTableListsEveryVehicleWithItsServicesCdgnssVisionAndFilter) {
  // GIVEN a chief and two deputies in flight
  swarm.estimator.rejections = {{"estimator.cooperative.gate_rejected", 4}, {"estimator.zupt.too_old", 9}};
  // WHEN the monitor's feed runs for 3 s
  fly(3.0);
  // THEN its snapshots, four a second, list the three vehicles with their roles
  const json s = last_snapshot();
  EXPECT_NEAR(static_cast<double>(of_type("snapshot").size()), 3.0 / 0.25, 1.5);
  EXPECT_NEAR(s["t_s"].get<double>(), 3.0, 0.25);
  const auto steps = std::lround(s["t_s"].get<double>() / 0.1);  // of the swarm, up to this snapshot
  EXPECT_TRUE(s["scored"].get<bool>());
  ASSERT_EQ(s["vehicles"].size(), 3u);
  const json chief = *find(s["vehicles"], "id", "chief");
  EXPECT_EQ(chief["role"], "chief");
  EXPECT_EQ(chief["fix"], "single");
  for (const char* name : {"estimator", "gnss", "sensors", "vision"}) {
    const auto svc = find(chief["services"], "name", name);
    ASSERT_TRUE(svc) << name;
    EXPECT_TRUE((*svc)["alive"].get<bool>()) << name;
  }
  // the chief's vision detections per deputy and its rejections, from vehicle/status
  EXPECT_EQ(chief["vision"]["by_deputy"]["deputy1"], steps);
  EXPECT_EQ(chief["vision"]["rejections"], 3);
  EXPECT_EQ(chief["vision"]["by_reason"]["vision.low_score"], 3);
  // the filter's phase and mode, and its innovation-gate rejections by source (not the others)
  EXPECT_EQ(chief["filter"]["phase"], "navigating");
  EXPECT_EQ(chief["filter"]["mode"], "navigating");
  EXPECT_EQ(chief["filter"]["gate_rejections"], 4);
  EXPECT_EQ(chief["filter"]["gate_by_source"]["cooperative"], 4);
  EXPECT_EQ(chief["filter"]["deputies_used"], json::array({"deputy1", "deputy2"}));
  // each deputy with its CDGNSS fix, fix ratio and age at the chief, and the chief's detections of it
  for (const char* d : {"deputy1", "deputy2"}) {
    const json v = *find(s["vehicles"], "id", d);
    EXPECT_EQ(v["role"], "deputy");
    EXPECT_TRUE(v["online"].get<bool>());
    EXPECT_EQ(v["cdgnss"]["chief"], "chief");
    EXPECT_EQ(v["cdgnss"]["status"], "fixed");
    EXPECT_DOUBLE_EQ(v["cdgnss"]["fix_ratio"].get<double>(), 1.0);  // of the last 100 baselines heard
    EXPECT_DOUBLE_EQ(v["cdgnss"]["engine_fix_ratio"].get<double>(), 0.95);
    EXPECT_DOUBLE_EQ(v["cdgnss"]["age_s"].get<double>(), 0.1);
    EXPECT_EQ(v["detections"], steps);
    EXPECT_EQ(v["filter"], nullptr);
  }
  // AND the formation: each deputy's NED baseline around the chief with its sigmas
  ASSERT_EQ(s["formations"].size(), 1u);
  EXPECT_EQ(s["formations"][0]["chief"], "chief");
  const json d2 = *find(s["formations"][0]["deputies"], "id", "deputy2");
  EXPECT_EQ(d2["r_sd_ned_m"], json::array({0.0, 100.0, -2.0}));
  EXPECT_NEAR(d2["sigma_ned_m"][0].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(d2["sigma_ned_m"][1].get<double>(), 0.02, 1e-12);
  EXPECT_NEAR(d2["sigma_ned_m"][2].get<double>(), 0.03, 1e-12);
  EXPECT_TRUE(s["alarms"].empty()) << s["alarms"].dump();
}

TEST_F(StationFeedOnTheBus, BiasPointsCarryTheirSigmasAndTheErrorAgainstTruth) {
  // GIVEN a chief whose accelerometer x bias is estimated 5 mm/s^2 above the truth
  // WHEN the feed runs for 3 s
  fly(3.0);
  // THEN it sends the chief's biases every half second of nav/state time
  const std::vector<json> bias = of_type("bias");
  ASSERT_NEAR(static_cast<double>(bias.size()), 6.0, 1.0);
  const json& b = bias.back();
  EXPECT_EQ(b["vehicle"], "chief");
  EXPECT_EQ(b["mode"], "navigating");
  EXPECT_DOUBLE_EQ(b["acc_b_mps2"][0].get<double>(), kAccBias_mps2);
  EXPECT_DOUBLE_EQ(b["gyro_b_radps"][2].get<double>(), kGyroBias_radps);
  EXPECT_NEAR(b["acc_sigma_b_mps2"][0].get<double>(), 2e-3, 1e-12);
  EXPECT_NEAR(b["acc_sigma_b_mps2"][1].get<double>(), 1e-3, 1e-12);
  EXPECT_NEAR(b["acc_err_b_mps2"][0].get<double>(), kAccBias_mps2 - kAccTruth_mps2, 1e-12);
  EXPECT_NEAR(b["gyro_err_b_radps"][2].get<double>(), kGyroBias_radps, 1e-12);
  for (std::size_t i = 1; i < bias.size(); ++i)
    EXPECT_GE(bias[i]["t_s"].get<double>() - bias[i - 1]["t_s"].get<double>(), 0.5 - 1e-9);
  // AND a nav/state with a short covariance has no sigmas: null, not a number
  swarm.short_covariance = true;
  fly(1.0);
  const json s = of_type("bias").back();
  EXPECT_TRUE(s["acc_sigma_b_mps2"].is_null()) << s.dump();
  EXPECT_TRUE(s["gyro_sigma_b_radps"].is_null()) << s.dump();
  EXPECT_DOUBLE_EQ(s["acc_b_mps2"][0].get<double>(), kAccBias_mps2);
}

TEST_F(StationFeedOnTheBus, ADeputysLeaveIsAnEventAndAnAlarmAtOnceAndALaterClientGetsTheHistory) {
  // GIVEN the swarm in flight for 3 s
  fly(3.0);
  // WHEN deputy2's gnss is killed (its process gone) at 3 s
  bus::inproc::kill(swarm.deputies[1]->bus);
  swarm.deputy_fix[1].reset();
  fly(1.0);
  // THEN the feed sends deputy2's leave, as a vehicle and as its gnss service, within a step
  std::optional<json> vehicle_left, service_left;
  for (const json& e : of_type("event")) {
    if (e["vehicle"] != "deputy2" || e["kind"] != "leave") continue;
    (e["service"].is_null() ? vehicle_left : service_left) = e;
  }
  ASSERT_TRUE(vehicle_left);
  ASSERT_TRUE(service_left);
  EXPECT_EQ((*service_left)["service"], "gnss");
  EXPECT_EQ((*service_left)["reason"], "liveliness_lost");
  EXPECT_NEAR((*vehicle_left)["t_s"].get<double>(), 3.0, 0.15);
  // AND alarms: deputy2 lost and its gnss down; the table shows it gone
  const auto lost = alarm("deputy_lost", "deputy2", true);
  ASSERT_TRUE(lost);
  EXPECT_NEAR((*lost)["t_s"].get<double>(), 3.0, 0.15);
  EXPECT_TRUE(alarm("service_down", "deputy2", true));
  EXPECT_FALSE(alarm("deputy_lost", "deputy1", true));
  EXPECT_FALSE((*find(last_snapshot()["vehicles"], "id", "deputy2"))["online"].get<bool>());
  EXPECT_EQ(last_snapshot()["alarms"].size(), 2u);
  // AND a client that connects now gets the last snapshot, the bias history and the events
  const json hello = json::parse(feed.hello());
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["snapshot"], last_snapshot());
  EXPECT_EQ(hello["bias"].size(), of_type("bias").size());
  EXPECT_TRUE(find(hello["events"], "kind", "leave"));
  EXPECT_TRUE(find(hello["events"], "type", "alarm"));
}

TEST_F(StationFeedOnTheBus, AFloatBaselineTooLongARealigningAndADivergingFilterRaiseAlarmsThatClear) {
  // GIVEN the swarm navigating for 3 s
  fly(3.0);
  // WHEN deputy1's baseline stays float for 12 s
  swarm.deputy1_float = true;
  fly(9.0);
  EXPECT_FALSE(alarm("cdgnss_float", "chief", true));  // 9 s: not yet
  fly(3.0);
  // THEN the chief's cdgnss_float alarm names deputy1 after 10 s, and clears once it is fixed
  const auto fl = alarm("cdgnss_float", "chief", true);
  ASSERT_TRUE(fl);
  EXPECT_EQ((*fl)["subject"], "deputy1");
  EXPECT_NEAR((*fl)["t_s"].get<double>() - (*fl)["since_s"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR((*fl)["t_s"].get<double>(), 13.1, 0.15);
  // and the table's fix ratio of deputy1 (the last 100 baselines: 10 s) has fallen to none fixed
  EXPECT_DOUBLE_EQ((*find(last_snapshot()["vehicles"], "id", "deputy1"))["cdgnss"]["fix_ratio"].get<double>(),
                   0.0);
  swarm.deputy1_float = false;
  fly(0.5);
  EXPECT_TRUE(alarm("cdgnss_float", "chief", false));
  // WHEN the estimator goes back to aligning, and its gate rejections jump by 25
  swarm.estimator_phase = "aligning";
  swarm.estimator.rejections = {{"estimator.cooperative.gate_rejected", 25}};
  fly(2.0);
  // THEN the chief's filter is realigning and diverging
  EXPECT_TRUE(alarm("filter_realigning", "chief", true));
  EXPECT_TRUE(alarm("filter_diverging", "chief", true));
  // AND both clear when it navigates again and no gate rejection comes for the window (10 s)
  swarm.estimator_phase = "navigating";
  fly(12.0);
  EXPECT_TRUE(alarm("filter_realigning", "chief", false));
  EXPECT_TRUE(alarm("filter_diverging", "chief", false));
  EXPECT_TRUE(feed.active_alarms().empty());
}

}  // namespace
}  // namespace coopnav::monitor_service
