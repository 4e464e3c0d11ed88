// coopnav sensors: a vehicle's IMU and magnetometer -> coopnav/imu, coopnav/mag (and in a
// simulation its truth -> coopnav/sim/truth), paced by the run clock (services/sensors). The
// streams come from the scenario's simulator or, with --source imu-csv:FILE, a recorded IMU log
// replayed onto coopnav/imu (rotated into the body frame, on the run clock or at --replay-speed).
// A real IMU driver would replace this process and publish the same topics.
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/services/sensors/node.hpp"
#include "sensor_streams.hpp"

namespace coopnav::cli {
namespace {

struct SensorsOptions {
  swarm::ServiceOptions service;
  double truth_rate_hz = 10.0;
  std::string source = "sim";  // sim | imu-csv:FILE
  bool clock_given = false, replay_speed_given = false;
  double replay_speed = 1.0;
  int week = 0;
  std::vector<double> mounting_rpy_deg{0.0, 0.0, 0.0};
  double time_offset_s = 0.0, status_period_s = 1.0;
};

using ull = unsigned long long;

int run_sensors(const SensorsOptions& o) {
  const swarm::ServiceOptions& opt = o.service;
  constexpr std::string_view kLog = "imu-csv:";
  const bool logged = o.source != "sim";
  if (logged && o.source.rfind(kLog, 0) != 0)
    throw std::invalid_argument("--source: '" + o.source + "' is not sim or imu-csv:FILE");
  if (!logged && opt.scenario.empty()) throw std::invalid_argument("--source sim needs --scenario");
  if (o.replay_speed_given && o.clock_given)
    throw std::invalid_argument(
        "give --replay-speed or --clock, not both (the clock's RATE is the replay speed)");
  swarm::install_stop_handlers();
  sensors_service::Streams streams;
  sensors_service::CoreConfig config;
  sensors_service::NodeOptions node_options;
  node_options.software_version = COOPNAV_VERSION;
  std::optional<swarm::ReplayClock> clock;
  std::string what;
  if (logged) {
    LoggedImu log =
        logged_imu_stream(o.source.substr(kLog.size()), o.week, o.mounting_rpy_deg, o.time_offset_s);
    clock.emplace(opt.clock, o.clock_given, o.replay_speed, log.first_gps_ns);
    config.end_gps_ns = opt.duration_s > 0.0
                            ? log.first_gps_ns + static_cast<std::int64_t>(opt.duration_s * 1e9)
                            : log.last_gps_ns;
    node_options.imu_source = "imu-csv";
    node_options.status_messages = {"source " + o.source, log.counters_text};
    what = "source " + o.source + ", GPS week " + std::to_string(log.gps_week) + "; " + log.counters_text +
           (log.first_rejection.empty() ? "" : "; first: " + log.first_rejection);
    streams = std::move(log.streams);
  } else {
    SimulatedSensors sim = simulated_sensor_streams(opt, o.truth_rate_hz);
    clock.emplace(sim.clock.spec(), true, 1.0, std::nullopt);  // the scenario's run clock
    config.end_gps_ns = sim.end_gps_ns;
    config.skip_older_than_ns = 0;  // a restarted simulated source starts at the present
    node_options.truth_scenario = sim.scenario_name;
    node_options.truth_seed = sim.seed;
    what = sim.chief ? "chief: imu, mag and truth" : "deputy: truth";
    streams = std::move(sim.streams);
  }
  node_options.status_interval_s = o.status_period_s;
  sensors_service::SensorsCore core(std::move(streams), config);
  bus::Bus bus(clock->bus_options(opt));
  sensors_service::SensorsNode node(bus, core, node_options);
  services::log_info("sensors", services::printf_string("%s on %s domain %d, clock %s, %s",
                                                        opt.vehicle.c_str(), opt.dds.c_str(), opt.domain,
                                                        clock->describe().c_str(), what.c_str()));
  while (!swarm::stop_requested() && core.phase() != sensors_service::Phase::done) {
    // As fast as possible, the run's time is the stamp last handed over.
    const std::int64_t now = clock->as_fast_as_possible() ? config.end_gps_ns : clock->now_gps_ns();
    node.poll(now);
    if (clock->as_fast_as_possible())
      clock->handed_over(std::min(core.next_due_gps_ns(), config.end_gps_ns));
    else
      swarm::nap_ms(2);
  }
  node.publish_status(clock->now_gps_ns(), true);
  if (logged)
    services::log_info("sensors", services::printf_string(
                                      "%s done: source %s: %llu imu samples published (%llu refused by the "
                                      "bus, %llu before the run's time skipped); %s",
                                      opt.vehicle.c_str(), o.source.c_str(), ull(node.published()),
                                      ull(node.refused_by_bus()), ull(core.skipped()),
                                      node_options.status_messages.back().c_str()));
  else
    services::log_info("sensors",
                       services::printf_string("%s done: %llu imu, %llu mag, %llu truth samples published",
                                               opt.vehicle.c_str(), ull(core.handed_out_imu()),
                                               ull(core.handed_out_mag()), ull(core.handed_out_truth())));
  return 0;
}

}  // namespace

void add_sensors_command(CLI::App& app, Registry& registry) {
  auto o = std::make_shared<SensorsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sensors",
      "a vehicle's IMU and magnetometer -> imu, mag (simulated, with sim/truth; or a recorded IMU log)");
  swarm::add_service_options(*cmd, o->service);
  cmd->get_option("--scenario")->required(false);
  cmd->add_option("--truth-rate", o->truth_rate_hz, "sim/truth rate, Hz")->check(CLI::Range(0.1, 200.0));
  cmd->add_option(
      "--source", o->source,
      "sim (the scenario) or imu-csv:FILE (a recorded IMU log: GPS time of week, specific force m/s^2, "
      "angular rate rad/s in the sensor frame; see docs/deploy.md)");
  cmd->add_option(
         "--replay-speed", o->replay_speed,
         "recorded logs: data seconds per wall second (default 1, real time); 0: as fast as possible")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--week", o->week,
                  "recorded logs: GPS week of the stamps (default: the file's '# GPS week N' line)")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--imu-mounting-rpy-deg", o->mounting_rpy_deg,
                  "recorded logs: sensor to body rotation as roll,pitch,yaw in degrees (f_b = C f_s, Groves' "
                  "Euler_to_CTM)")
      ->expected(3)
      ->delimiter(',');
  cmd->add_option("--imu-time-offset", o->time_offset_s, "recorded logs: seconds added to every stamp");
  cmd->add_option("--status-period", o->status_period_s, "seconds between vehicle/status reports")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->callback([&registry, o, cmd] {
    o->clock_given = cmd->count("--clock") > 0;
    o->replay_speed_given = cmd->count("--replay-speed") > 0;
    registry.action = [o] {
      try {
        return run_sensors(*o);
      } catch (const std::exception& e) {
        services::log_error("sensors", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
