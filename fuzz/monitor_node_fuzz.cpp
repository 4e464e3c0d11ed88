// The ground station's monitor node fed every topic it reads (gnss/fix, cdgnss/baseline,
// vision/los, nav/state, vehicle/status, sim/truth) as the fuzzer writes them.
#include <cstdint>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/monitor/core.hpp"
#include "coopnav/services/monitor/node.hpp"
#include "coopnav/services/monitor/report.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "message_feed.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
  bus::StepClock clock(fuzz::kStart_ns);
  fuzz::MessageFeed feed(clock);
  feed.add_topic<v1::GnssFix>(bus::topic::gnss_fix);
  feed.add_topic<v1::CdgnssBaseline>(bus::topic::cdgnss_baseline);
  feed.add_topic<v1::VisionLos>(bus::topic::vision_los);
  feed.add_topic<v1::NavState>(bus::topic::nav_state);
  feed.add_topic<v1::VehicleStatus>(bus::topic::vehicle_status);
  feed.add_topic<v1::SimTruth>(bus::topic::sim_truth);
  monitor_service::CoreConfig config;
  config.t0_gps_ns = fuzz::kStart_ns;
  config.max_vehicles = 3;
  config.max_deputies = 2;
  monitor_service::MonitorCore core(config);
  {
    bus::Bus own(bus::inproc::options("ground", clock, fuzz::kDomain));
    monitor_service::NodeOptions options;
    options.subscribe_truth = true;
    monitor_service::MonitorNode node(own, core, options);
    // Every report formatted as the command prints it (JSON lines and the table).
    feed.run({data, size}, [&](std::int64_t now) {
      for (const monitor_service::Report& r : node.poll(now)) {
        node.inspect([&](const monitor_service::MonitorCore& c) {
          (void)monitor_service::json_line(r, c);
          (void)monitor_service::text_line(r, c);
        });
      }
      node.inspect([&](const monitor_service::MonitorCore& c) {
        (void)monitor_service::table(c, now);
        (void)monitor_service::interval_json_lines(c, now);
        (void)monitor_service::summary_json(c, {});
      });
    });
  }
  return 0;
}
