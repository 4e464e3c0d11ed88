// The monitor service on the in-process bus and a step clock (GIVEN/WHEN/THEN): vehicles and
// services joining, leaving and restarting, bad and abusive traffic, with and without a scenario.
#include "coopnav/services/monitor/node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "bus_state.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/services/monitor/report.hpp"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "monitor_on_the_bus.hpp"

namespace coopnav::monitor_service {
namespace {

using namespace on_the_bus;

TEST_F(MonitorOnTheBus, ADeputyJoiningAndLeavingMidRunIsSeenAsPeerAndAsService) {
  // GIVEN a chief's estimator publishing nav/state at 2 Hz
  Service estimator(clock, "chief", "estimator");
  bus::Publisher<v1::NavState> nav(estimator.bus, bus::topic::nav_state);
  std::unique_ptr<Service> deputy;
  std::unique_ptr<bus::Publisher<v1::GnssFix>> fix;
  auto swarm = [&](std::int64_t t) {
    if ((t - kStart_ns) % 500'000'000 == 0) {
      auto m = nav_message(t, deputy ? std::vector<std::string>{"deputy1"} : std::vector<std::string>{});
      nav.publish(m);
    }
    if (fix) {
      v1::GnssFix f;
      f.mutable_header()->set_t_gps_ns(t);
      f.set_status(v1::FIX_STATUS_SINGLE);
      fix->publish(f);
    }
  };
  run(2.0, swarm);
  // WHEN deputy1's gnss joins at 2 s, is killed at 5 s and comes back at 7 s
  deputy = std::make_unique<Service>(clock, "deputy1", "gnss");
  fix = std::make_unique<bus::Publisher<v1::GnssFix>>(deputy->bus, bus::topic::gnss_fix);
  run(3.0, swarm);
  EXPECT_EQ(view("deputy1").fix, FixStatus::single);
  bus::inproc::kill(deputy->bus);
  run(2.0, swarm);
  EXPECT_FALSE(view("deputy1").online);
  fix.reset();
  deputy = std::make_unique<Service>(clock, "deputy1", "gnss");
  fix = std::make_unique<bus::Publisher<v1::GnssFix>>(deputy->bus, bus::topic::gnss_fix);
  run(2.0, swarm);
  // THEN the monitor saw deputy1 join, leave (liveliness lost) and join again, on gnss/fix and as
  // its gnss service, and the chief's estimator never left
  std::vector<std::string> peers;
  for (const auto& p : all_of<PeerReport>())
    if (p.vehicle == "deputy1")
      peers.push_back(std::string(p.joined ? "joined" : "left") + "/" + std::string(to_string(p.reason)));
  EXPECT_EQ(peers, (std::vector<std::string>{"joined/none", "left/liveliness_lost", "joined/none"}));
  const auto gnss = changes_of("deputy1", "gnss");
  ASSERT_EQ(gnss.size(), 3u);
  EXPECT_FALSE(gnss[1].alive);
  EXPECT_EQ(gnss[1].reason, LeaveReason::liveliness_lost);
  EXPECT_NEAR(core->seconds_since_t0(gnss[1].t_gps_ns), 5.0, 0.15);
  EXPECT_TRUE(view("deputy1").services.at("gnss").alive);
  EXPECT_EQ(changes_of("chief", "estimator").size(), 1u);
  EXPECT_EQ(view("chief").deputies_used, std::vector<std::string>{"deputy1"});
  EXPECT_EQ(view("chief").role, "chief");
}

TEST_F(MonitorOnTheBus, ARestartedServiceLeavesAndComesBackWhileTheVehiclesOtherServicesStay) {
  // GIVEN the chief's sensors and estimator, each publishing its vehicle/status every second
  Service sensors(clock, "chief", "sensors");
  auto estimator = std::make_unique<Service>(clock, "chief", "estimator");
  auto nav = std::make_unique<bus::Publisher<v1::NavState>>(estimator->bus, bus::topic::nav_state);
  std::string phase = "navigating";
  auto swarm = [&](std::int64_t t) {
    if ((t - kStart_ns) % 1'000'000'000 != 0) return;
    sensors.publish_status(t);
    if (!estimator) return;
    estimator->publish_status(t, phase);
    auto m = nav_message(t);
    nav->publish(m);
  };
  run(3.0, swarm);
  ASSERT_TRUE(view("chief").services.at("estimator").alive);
  // WHEN the estimator's process stops cleanly at 3 s and a new one starts at 5 s, levelling first
  nav.reset();
  estimator.reset();
  run(2.0, swarm);
  estimator = std::make_unique<Service>(clock, "chief", "estimator");
  nav = std::make_unique<bus::Publisher<v1::NavState>>(estimator->bus, bus::topic::nav_state);
  phase = "levelling";
  run(1.5, swarm);
  phase = "navigating";
  run(1.5, swarm);
  // THEN the estimator left with its writer gone and came back; its phases were reported; the
  // sensors never left
  const auto e = changes_of("chief", "estimator");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_TRUE(e[0].alive);
  EXPECT_FALSE(e[1].alive);
  EXPECT_EQ(e[1].reason, LeaveReason::writer_gone);
  EXPECT_TRUE(e[2].alive);
  EXPECT_EQ(changes_of("chief", "sensors").size(), 1u);
  std::vector<std::string> phases;
  for (const auto& p : all_of<PhaseReport>())
    if (p.service == "estimator") phases.push_back(p.phase);
  EXPECT_EQ(phases, (std::vector<std::string>{"navigating", "levelling", "navigating"}));
  const ServiceView& sv = view("chief").services.at("estimator");
  EXPECT_TRUE(sv.alive);
  EXPECT_EQ(sv.phase, "navigating");
  EXPECT_EQ(sv.state, ServiceState::running);
}

TEST_F(MonitorOnTheBus, AServiceWhoseStatusStopsLeavesOnTheTimeoutAndAStoppingOneAtOnce) {
  // GIVEN a deputy's receiver service and its vision service, status every second
  Service gnss(clock, "deputy1", "gnss");
  Service vision(clock, "deputy1", "vision");
  bool gnss_hung = false;
  auto swarm = [&](std::int64_t t) {
    if ((t - kStart_ns) % 1'000'000'000 != 0) return;
    if (!gnss_hung) gnss.publish_status(t);
    vision.publish_status(t);
  };
  run(2.0, swarm);
  // WHEN the gnss service hangs (its writer alive, no status) and vision says it is stopping
  gnss_hung = true;
  run(4.0, swarm);
  EXPECT_TRUE(view("deputy1").services.at("gnss").alive);  // within the 5 s time-out
  vision.publish_status(clock.now_gps_ns(), "", v1::SERVICE_STATE_STOPPING);
  run(3.0, [&](std::int64_t) {});
  // THEN gnss left on the status time-out, vision at once as stopping, and the health lines say so
  const auto g = changes_of("deputy1", "gnss");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[1].reason, LeaveReason::status_timeout);
  EXPECT_NEAR(core->seconds_since_t0(g[1].t_gps_ns), 7.1, 0.15);
  const auto v = changes_of("deputy1", "vision");
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1].reason, LeaveReason::stopping);
  const auto lines = interval_json_lines(*core, clock.now_gps_ns());
  const auto health = std::find_if(lines.begin(), lines.end(), [](const std::string& l) {
    return l.find("\"event\":\"health\"") != std::string::npos &&
           l.find("\"service\":\"gnss\"") != std::string::npos;
  });
  ASSERT_NE(health, lines.end());
  EXPECT_NE(health->find("\"alive\":false,\"reason\":\"status_timeout\""), std::string::npos) << *health;
  // WHEN it answers again THEN it is alive again
  gnss.publish_status(clock.now_gps_ns() + 1);
  run(0.2);
  EXPECT_EQ(changes_of("deputy1", "gnss").size(), 3u);
  EXPECT_TRUE(view("deputy1").services.at("gnss").alive);
}

// Writes a nav/state with a chosen sequence number and stamp, as a misbehaving participant can.
struct RawNavWriter {
  RawNavWriter(const bus::StepClock& clock, const std::string& vehicle)
      : bus(inproc(vehicle, clock)),
        writer(bus.state()->participant->create_writer(bus::find_topic(bus::topic::nav_state))) {}
  void write(std::uint64_t seq, std::int64_t stamp_ns) {
    v1::NavState m = nav_message(stamp_ns);
    m.mutable_header()->set_schema(v1::SCHEMA_VERSION_1);
    m.mutable_header()->set_vehicle(bus.vehicle());
    m.mutable_header()->set_seq(seq);
    m.mutable_header()->set_message_type("coopnav.v1.NavState");
    const std::string bytes = m.SerializeAsString();
    writer->write(bus.vehicle(), "", seq, stamp_ns, reinterpret_cast<const std::uint8_t*>(bytes.data()),
                  bytes.size());
  }
  bus::Bus bus;
  std::unique_ptr<bus::detail::EnvelopeWriter> writer;
};

TEST_F(MonitorOnTheBus, DuplicatedOutOfOrderStaleAndLateSamplesAreCountedAndNotShownAsNew) {
  // GIVEN a chief whose nav/state reached the monitor at 10 s
  run(10.0);
  RawNavWriter chief(clock, "chief");
  const std::int64_t now = clock.now_gps_ns();
  chief.write(1, now);
  // WHEN the same sample comes again, an older one after it, one 40 s old and one 3 s late
  chief.write(1, now);                // duplicated
  chief.write(2, now - 500'000'000);  // out of order
  chief.write(3, now + 1);            // in order
  RawNavWriter other(clock, "deputy7");
  other.write(1, now - 40'000'000'000);  // stale: 40 s old on arrival
  other.write(2, now - 3'000'000'000);   // late: 3 s old, after the stale one
  run(0.1);
  // THEN each is counted under its reason, only the good and the late one are reported, the late flagged
  EXPECT_EQ(view("chief").rejected.of("monitor.duplicate"), 1u);
  EXPECT_EQ(view("chief").rejected.of("monitor.out_of_order"), 1u);
  EXPECT_EQ(view("chief").nav_states, 2u);
  EXPECT_EQ(view("deputy7").rejected.of("monitor.stale"), 1u);
  EXPECT_EQ(view("deputy7").late, 1u);
  const auto navs = all_of<NavReport>();
  ASSERT_EQ(navs.size(), 3u);
  EXPECT_FALSE(navs[0].late);
  EXPECT_TRUE(navs[2].late);
  EXPECT_NE(json_line(navs[2], *core).find("\"late\":true"), std::string::npos);
  const ReasonCounts all = node->all_rejections();
  EXPECT_EQ(all.of("monitor.duplicate") + all.of("monitor.out_of_order") + all.of("monitor.stale"), 3u);
}

TEST_F(MonitorOnTheBus, NanAndInfFieldsAreRefusedAndEveryJsonLineStaysValid) {
  // GIVEN a chief's estimator
  Service estimator(clock, "chief", "estimator");
  bus::Publisher<v1::NavState> nav(estimator.bus, bus::topic::nav_state);
  // WHEN it sends a NaN heading, an infinite covariance, and a good state with a short covariance
  auto bad = nav_message(clock.now_gps_ns() + 1);
  bad.mutable_attitude()->set_heading_rad(std::numeric_limits<double>::quiet_NaN());
  nav.publish(bad);
  auto inf = nav_message(clock.now_gps_ns() + 2);
  inf.mutable_error_covariance()->set_values(7, std::numeric_limits<double>::infinity());
  nav.publish(inf);
  auto shorter = nav_message(clock.now_gps_ns() + 3);
  shorter.mutable_error_covariance()->clear_values();
  shorter.mutable_accel_bias_b_mps2()->set_x(1e-3);
  nav.publish(shorter);
  run(0.1);
  // THEN the two are refused as non-finite, the third shown with its missing sigmas as null
  EXPECT_EQ(view("chief").rejected.of("monitor.non_finite"), 2u);
  const auto navs = all_of<NavReport>();
  ASSERT_EQ(navs.size(), 1u);
  const std::string line = json_line(navs[0], *core);
  EXPECT_NE(line.find("\"att_sigma_deg\":null"), std::string::npos) << line;
  std::vector<std::string> lines = interval_json_lines(*core, clock.now_gps_ns());
  lines.push_back(line);
  lines.push_back(summary_json(*core, node->all_rejections()));
  for (const std::string& l : lines) {
    EXPECT_EQ(l.find("nan"), std::string::npos) << l;
    EXPECT_EQ(l.find("inf"), std::string::npos) << l;
    EXPECT_EQ(l.front(), '{');
    EXPECT_EQ(l.back(), '}');
  }
  EXPECT_EQ(table(*core, clock.now_gps_ns()).find("nan"), std::string::npos);
}

TEST_F(MonitorOnTheBus, AFloodingVehicleIsCappedWhileTheOthersAreAllShown) {
  // GIVEN a chief's estimator at 2 Hz and a rogue that sends 5000 gnss/fix and 2000 nav/state a step
  Service estimator(clock, "chief", "estimator");
  bus::Publisher<v1::NavState> nav(estimator.bus, bus::topic::nav_state);
  bus::Bus rogue(inproc("rogue", clock));
  bus::Publisher<v1::GnssFix> flood(rogue, bus::topic::gnss_fix);
  bus::Publisher<v1::NavState> flood_nav(rogue, bus::topic::nav_state);
  std::uint64_t chief_sent = 0;
  // WHEN that goes on for 2 s
  run(2.0, [&](std::int64_t t) {
    if ((t - kStart_ns) % 500'000'000 == 0) {
      auto m = nav_message(t);
      if (nav.publish(m) == bus::PublishResult::ok) ++chief_sent;
    }
    if ((t - kStart_ns) % 1'000'000'000 != 0) return;  // a burst each second
    for (int i = 0; i < 5000; ++i) {
      v1::GnssFix f;
      f.mutable_header()->set_t_gps_ns(t - 5000 + i);
      flood.publish(f);
    }
    for (int i = 0; i < 2000; ++i) {
      auto m = nav_message(t - 2000 + i);
      flood_nav.publish(m);
    }
  });
  // THEN the rogue's samples beyond 500 a second per stream are refused as a flood, and every
  // nav/state of the chief was shown
  EXPECT_EQ(view("rogue").fixes, 2u * 500u);
  EXPECT_EQ(view("rogue").rejected.of("monitor.flood"), 2u * (4500u + 1500u));
  EXPECT_EQ(view("chief").nav_states, chief_sent);
  EXPECT_EQ(view("chief").rejected.total(), 0u);
  std::size_t chief_lines = 0, rogue_lines = 0;
  for (const auto& n : all_of<NavReport>()) (n.vehicle == "chief" ? chief_lines : rogue_lines)++;
  EXPECT_EQ(chief_lines, chief_sent);
  EXPECT_EQ(rogue_lines, 2u * 500u);
}

TEST_F(MonitorOnTheBus, WithoutAScenarioNoTruthIsSubscribedAndNoErrorIsShown) {
  // GIVEN a monitor started from a domain alone, and a simulator publishing sim/truth anyway
  Service estimator(clock, "chief", "estimator");
  bus::Publisher<v1::NavState> nav(estimator.bus, bus::topic::nav_state);
  bus::Publisher<v1::SimTruth> truth(estimator.bus, bus::topic::sim_truth);
  // WHEN nav/state and truth arrive
  run(1.0, [&](std::int64_t t) {
    v1::SimTruth s;
    s.mutable_header()->set_t_gps_ns(t);
    truth.publish(s);
    auto m = nav_message(t);
    nav.publish(m);
  });
  // THEN it subscribes no sim/ topic, its nav lines carry no error fields and the table shows "-"
  for (const std::string& t : node->subscribed_topics()) EXPECT_EQ(t.find("sim/"), std::string::npos) << t;
  const auto navs = all_of<NavReport>();
  ASSERT_EQ(navs.size(), 10u);
  const std::string line = json_line(navs.back(), *core);
  EXPECT_EQ(line.find("heading_err_deg"), std::string::npos) << line;
  const std::string text = table(*core, clock.now_gps_ns());
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  EXPECT_NE(text.find(" - "), std::string::npos) << text;
}

TEST_F(MonitorOnTheBus, WithAScenarioNavStateIsScoredAgainstTruth) {
  // GIVEN a monitor of a simulation, scoring against sim/truth
  start_monitor(true);
  Service sensors(clock, "chief", "sensors");
  bus::Publisher<v1::SimTruth> truth(sensors.bus, bus::topic::sim_truth);
  Service estimator(clock, "chief", "estimator");
  bus::Publisher<v1::NavState> nav(estimator.bus, bus::topic::nav_state);
  // WHEN truth has heading 0.4 rad and the estimate 0.5 rad
  run(1.0, [&](std::int64_t t) {
    v1::SimTruth s;
    s.mutable_header()->set_t_gps_ns(t);
    s.mutable_attitude()->set_heading_rad(0.4);
    truth.publish(s);
    auto m = nav_message(t);
    nav.publish(m);
  });
  // THEN the heading error is 0.1 rad, in the JSON line, and sensors counts as a live service
  const auto navs = all_of<NavReport>();
  ASSERT_FALSE(navs.empty());
  ASSERT_TRUE(navs.back().heading_err_deg);
  EXPECT_NEAR(*navs.back().heading_err_deg, core::rad_to_deg(0.1), 1e-9);
  EXPECT_NE(json_line(navs.back(), *core).find("\"heading_err_deg\":5.7296"), std::string::npos);
  EXPECT_TRUE(view("chief").services.at("sensors").alive);
}

TEST_F(MonitorOnTheBus, EachServicesRejectionsAndTheBusDropsAreShownByReasonId) {
  // GIVEN an estimator that reports rejections in its status, and garbage on nav/state
  Service estimator(clock, "chief", "estimator");
  estimator.rejections = {{"estimator.stale_imu", 3}, {"bus.decode_failed", 2}};
  bus::Bus rogue(inproc("rogue", clock));
  auto raw = rogue.state()->participant->create_writer(bus::find_topic(bus::topic::nav_state));
  const std::string garbage = "\x08\x96\x01 not a protobuf";
  // WHEN both reach the monitor
  run(1.0, [&](std::int64_t t) {
    if ((t - kStart_ns) % 1'000'000'000 == 0) estimator.publish_status(t, "navigating");
    raw->write("rogue", "", 1 + static_cast<std::uint64_t>(t % 1000), t,
               reinterpret_cast<const std::uint8_t*>(garbage.data()), garbage.size());
  });
  // THEN the health line of chief/estimator lists its reasons, and the monitor's bus its own drops
  const auto lines = interval_json_lines(*core, clock.now_gps_ns());
  const auto health = std::find_if(lines.begin(), lines.end(), [](const std::string& l) {
    return l.find("\"event\":\"health\"") != std::string::npos;
  });
  ASSERT_NE(health, lines.end());
  EXPECT_NE(health->find("\"rejections\":{\"estimator.stale_imu\":3,\"bus.decode_failed\":2}"),
            std::string::npos)
      << *health;
  EXPECT_NE(health->find("\"phase\":\"navigating\""), std::string::npos) << *health;
  EXPECT_EQ(node->all_rejections().of("bus.decode_failed"), 10u);
  EXPECT_NE(table(*core, clock.now_gps_ns()).find("estimator.stale_imu:3"), std::string::npos);
}

}  // namespace
}  // namespace coopnav::monitor_service
