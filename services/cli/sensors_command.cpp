// coopnav sensors: the simulated IMU and magnetometer of one vehicle -> coopnav/imu,
// coopnav/mag, and its truth -> coopnav/sim/truth, paced by the run clock. The sim library
// models the chief's sensors; a deputy publishes its truth only. With --source imu-csv:FILE
// a recorded IMU log replays onto coopnav/imu instead (rotated into the body frame, on the
// run clock or at --replay-speed), with its counters in coopnav/vehicle/status. A real IMU
// driver would replace this process and publish the same topics.
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/status_counters.hpp"
#include "coopnav/v1/vehicle_status.pb.h"
#include "imu_log.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

void set_vec(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

int run_sensors(const swarm::ServiceOptions& opt, double truth_rate_hz) {
  swarm::install_stop_handlers();
  const swarm::SimContext ctx = swarm::load_sim(opt, true);
  const sim::VehicleSpec* me = nullptr;
  for (const auto& v : ctx.scenario.vehicles) {
    if (v.id == opt.vehicle) me = &v;
  }
  if (me == nullptr) {
    std::fprintf(stderr, "sensors: vehicle '%s' is not in scenario %s\n", opt.vehicle.c_str(), opt.scenario.c_str());
    return 2;
  }
  const bool chief = me->role == sim::Role::chief;
  bus::Bus bus(swarm::bus_options(opt, ctx.clock, opt.vehicle));
  bus::Publisher<v1::ImuSample> imu_pub(bus, bus::topic::imu);
  bus::Publisher<v1::MagSample> mag_pub(bus, bus::topic::mag);
  bus::Publisher<v1::SimTruth> truth_pub(bus, bus::topic::sim_truth);
  std::printf("sensors: %s (%s) on %s domain %d, clock %s\n", opt.vehicle.c_str(), chief ? "chief" : "deputy",
              opt.dds.c_str(), opt.domain, ctx.clock.spec().c_str());
  std::fflush(stdout);

  const auto& imu = ctx.streams.imu;
  const auto& heading = ctx.streams.heading;
  const std::uint64_t imu_interval_ns = static_cast<std::uint64_t>(std::llround(1e9 / ctx.scenario.imu.rate_hz));
  // Start where the run is now: a restarted process does not replay the past.
  const double t_start = std::max(0.0, ctx.now_s());
  std::size_t i_imu = 0, i_mag = 0;
  while (i_imu < imu.size() && imu[i_imu].t_s < t_start) ++i_imu;
  while (i_mag < heading.size() && heading[i_mag].t_s < t_start) ++i_mag;
  const double truth_dt = 1.0 / truth_rate_hz;
  double next_truth = std::ceil(t_start / truth_dt) * truth_dt;
  std::uint64_t published_imu = 0, published_mag = 0, published_truth = 0;
  v1::ImuSample m;
  v1::MagSample g;
  v1::SimTruth t;
  std::size_t i_bias = i_imu;  // true biases follow the IMU stream

  while (!swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s) break;
    if (chief) {
      for (; i_imu < imu.size() && imu[i_imu].t_s <= now; ++i_imu) {
        const auto& s = imu[i_imu];
        m.Clear();
        m.mutable_header()->set_t_gps_ns(ctx.gps_ns_at(s.t_s));
        m.mutable_header()->set_source("sim-imu");
        set_vec(m.mutable_rates()->mutable_angular_rate_b_radps(), s.angular_rate_b_radps);
        set_vec(m.mutable_rates()->mutable_specific_force_b_mps2(), s.specific_force_b_mps2);
        m.set_interval_ns(imu_interval_ns);
        m.set_temperature_c(std::nan(""));
        m.set_sensor_counter(i_imu);
        if (imu_pub.publish(m) == bus::PublishResult::ok) ++published_imu;
      }
      for (; i_mag < heading.size() && heading[i_mag].t_s <= now; ++i_mag) {
        g.Clear();
        g.mutable_header()->set_t_gps_ns(ctx.gps_ns_at(heading[i_mag].t_s));
        g.mutable_header()->set_source("sim-mag");
        g.set_has_heading(true);
        g.set_magnetic_heading_rad(heading[i_mag].heading_rad);
        g.set_magnetic_heading_sigma_rad(ctx.scenario.magnetometer.filter_sigma_deg * swarm::kDeg);
        g.set_temperature_c(std::nan(""));
        g.set_sensor_counter(i_mag);
        if (mag_pub.publish(g) == bus::PublishResult::ok) ++published_mag;
      }
    }
    for (; next_truth <= now && next_truth <= ctx.scenario.duration_s; next_truth += truth_dt) {
      const sim::TruthState x = sim::truth_at(*me->path, ctx.scenario.origin, next_truth);
      t.Clear();
      t.mutable_header()->set_t_gps_ns(ctx.gps_ns_at(next_truth));
      t.mutable_header()->set_source("sim");
      t.set_scenario(ctx.scenario.name);
      t.set_seed(ctx.seed);
      t.mutable_position()->set_lat_rad(x.lat_rad);
      t.mutable_position()->set_lon_rad(x.lon_rad);
      t.mutable_position()->set_height_m(x.height_m);
      set_vec(t.mutable_v_ned_mps(), x.v_ned_mps);
      set_vec(t.mutable_a_ned_mps2(), x.a_ned_mps2);
      t.mutable_q_nb()->set_w(x.q_nb.w());
      t.mutable_q_nb()->set_x(x.q_nb.x());
      t.mutable_q_nb()->set_y(x.q_nb.y());
      t.mutable_q_nb()->set_z(x.q_nb.z());
      t.mutable_attitude()->set_heading_rad(x.euler_321_rad.x());
      t.mutable_attitude()->set_pitch_rad(x.euler_321_rad.y());
      t.mutable_attitude()->set_roll_rad(x.euler_321_rad.z());
      set_vec(t.mutable_angular_rate_b_radps(), x.omega_ib_b_radps);
      set_vec(t.mutable_specific_force_b_mps2(), x.specific_force_b_mps2);
      if (chief && !imu.empty()) {
        while (i_bias + 1 < imu.size() && imu[i_bias + 1].t_s <= next_truth) ++i_bias;
        set_vec(t.mutable_accel_bias_b_mps2(), imu[i_bias].true_accel_bias_b_mps2);
        set_vec(t.mutable_gyro_bias_b_radps(), imu[i_bias].true_gyro_bias_b_radps);
        t.set_clock_bias_m(ctx.streams.true_receiver_clock_bias_m0 + ctx.scenario.gnss.receiver_clock_drift_mps * next_truth);
        t.set_clock_drift_mps(ctx.scenario.gnss.receiver_clock_drift_mps);
      }
      if (truth_pub.publish(t) == bus::PublishResult::ok) ++published_truth;
    }
    swarm::nap_ms(2);
  }
  std::printf("sensors: %s done: %llu imu, %llu mag, %llu truth samples published\n", opt.vehicle.c_str(),
              static_cast<unsigned long long>(published_imu), static_cast<unsigned long long>(published_mag),
              static_cast<unsigned long long>(published_truth));
  return 0;
}

struct ReplayOptions {
  std::string source = "sim";  // sim | imu-csv:FILE
  bool clock_given = false;
  double replay_speed = 1.0;
  bool replay_speed_given = false;
  int week = 0;
  std::vector<double> mounting_rpy_deg{0.0, 0.0, 0.0};
  double time_offset_s = 0.0;
  double status_period_s = 1.0;
};

unsigned long long ull(std::uint64_t v) { return static_cast<unsigned long long>(v); }

int run_imu_replay(const swarm::ServiceOptions& opt, const ReplayOptions& ro) {
  constexpr std::string_view kPrefix = "imu-csv:";
  if (ro.source.rfind(kPrefix, 0) != 0) {
    throw std::invalid_argument("--source: '" + ro.source + "' is not sim or imu-csv:FILE");
  }
  if (ro.replay_speed_given && ro.clock_given)
    throw std::invalid_argument("give --replay-speed or --clock, not both (the clock's RATE is the replay speed)");
  const std::string path = ro.source.substr(kPrefix.size());
  swarm::install_stop_handlers();
  ImuLogOptions lo;
  lo.gps_week = ro.week;
  lo.C_bs = sensor_to_body_from_rpy_deg(ro.mounting_rpy_deg[0], ro.mounting_rpy_deg[1], ro.mounting_rpy_deg[2]);
  lo.time_offset_s = ro.time_offset_s;
  const ImuLog log = read_imu_log(path, lo);
  const ImuLogCounters& c = log.counters;
  if (log.samples.empty()) throw std::runtime_error(path + ": no IMU sample in the file (" + log.first_rejection + ")");
  const std::int64_t first_ns = log.samples.front().t_gps_ns;
  const swarm::ReplayClock clock(opt.clock, ro.clock_given, ro.replay_speed, first_ns);
  bus::Bus bus(clock.bus_options(opt));
  bus::Publisher<v1::ImuSample> imu_pub(bus, bus::topic::imu);
  bus::Publisher<v1::VehicleStatus> status_pub(bus, bus::topic::vehicle_status);
  const std::string counters_text = "imu log: " + std::to_string(c.lines) + " lines, " + std::to_string(c.samples) +
                                    " samples, " + std::to_string(c.rejected()) + " rejected: " +
                                    std::to_string(c.malformed) + " malformed, " + std::to_string(c.non_finite) +
                                    " non-finite, " + std::to_string(c.backwards) + " backwards";
  std::printf("sensors: %s on %s domain %d, clock %s, source %s, GPS week %d; %s%s%s\n", opt.vehicle.c_str(),
              opt.dds.c_str(), opt.domain, clock.describe().c_str(), ro.source.c_str(), log.gps_week,
              counters_text.c_str(), log.first_rejection.empty() ? "" : "; first: ", log.first_rejection.c_str());
  std::fflush(stdout);

  const std::int64_t end_ns = opt.duration_s > 0.0 ? first_ns + static_cast<std::int64_t>(opt.duration_s * 1e9)
                                                   : log.samples.back().t_gps_ns;
  // Start where the run is now: a restarted process does not replay the past.
  std::size_t next = 0;
  while (next < log.samples.size() && log.samples[next].t_gps_ns < clock.now_gps_ns() - 1'000'000'000) ++next;
  const std::size_t skipped = next;
  std::uint64_t published = 0, failed = 0;
  const std::int64_t started_unix_ns = swarm::unix_now_ns();
  v1::ImuSample m;
  v1::VehicleStatus status;
  auto publish_status = [&](v1::ServiceState state) {
    status.Clear();
    status.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, clock.now_gps_ns()));
    status.mutable_header()->set_source("sensors");
    status.set_service("sensors");
    status.set_state(state);
    status.set_software_version(COOPNAV_VERSION);
    status.set_dds_vendor(opt.dds);
    status.set_uptime_ns(swarm::unix_now_ns() - started_unix_ns);
    bus::fill_status_counters(bus.counters(), status);
    status.add_messages("source " + ro.source);
    status.add_messages(counters_text);
    status.add_messages("published: " + std::to_string(published) + " imu samples");
    status_pub.publish(status, "sensors");
  };
  const std::int64_t period_ns = static_cast<std::int64_t>(ro.status_period_s * 1e9);
  std::int64_t next_status_ns = swarm::unix_now_ns();
  while (!swarm::stop_requested() && next < log.samples.size() && log.samples[next].t_gps_ns <= end_ns) {
    const std::int64_t due = clock.as_fast_as_possible() ? end_ns : clock.now_gps_ns();
    for (int burst = 0; next < log.samples.size() && log.samples[next].t_gps_ns <= std::min(due, end_ns) && burst < 4096;
         ++next, ++burst) {
      const ImuLogSample& s = log.samples[next];
      clock.handed_over(s.t_gps_ns);
      m.Clear();
      m.mutable_header()->set_t_gps_ns(s.t_gps_ns);
      m.mutable_header()->set_source("imu-csv");
      set_vec(m.mutable_rates()->mutable_angular_rate_b_radps(), s.angular_rate_b_radps);
      set_vec(m.mutable_rates()->mutable_specific_force_b_mps2(), s.specific_force_b_mps2);
      // The interval since the previous sample of the log (the rate of a logged IMU is irregular).
      m.set_interval_ns(next > 0 ? static_cast<std::uint64_t>(s.t_gps_ns - log.samples[next - 1].t_gps_ns) : 0);
      m.set_temperature_c(std::nan(""));
      m.set_sensor_counter(s.sensor_counter);
      if (imu_pub.publish(m) == bus::PublishResult::ok) ++published;
      else ++failed;
    }
    if (swarm::unix_now_ns() >= next_status_ns) {
      publish_status(v1::SERVICE_STATE_RUNNING);
      next_status_ns = swarm::unix_now_ns() + period_ns;
    }
    if (!clock.as_fast_as_possible()) swarm::nap_ms(2);
  }
  publish_status(v1::SERVICE_STATE_STOPPING);
  std::printf("sensors: %s done: source %s: %llu imu samples published (%llu refused by the bus, %zu before the run's "
              "time skipped); %s\n",
              opt.vehicle.c_str(), ro.source.c_str(), ull(published), ull(failed), skipped, counters_text.c_str());
  return 0;
}

}  // namespace

void add_sensors_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<swarm::ServiceOptions>();
  auto truth_rate = std::make_shared<double>(10.0);
  auto ro = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sensors", "a vehicle's IMU and magnetometer -> imu, mag (simulated, with sim/truth; or a recorded IMU log)");
  swarm::add_service_options(*cmd, *opt);
  cmd->get_option("--scenario")->required(false);
  cmd->add_option("--truth-rate", *truth_rate, "sim/truth rate, Hz")->check(CLI::Range(0.1, 200.0));
  cmd->add_option("--source", ro->source,
                  "sim (the scenario) or imu-csv:FILE (a recorded IMU log: GPS time of week, specific force m/s^2, "
                  "angular rate rad/s in the sensor frame; see docs/deploy.md)");
  cmd->add_option("--replay-speed", ro->replay_speed,
                  "recorded logs: data seconds per wall second (default 1, real time); 0: as fast as possible")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--week", ro->week, "recorded logs: GPS week of the stamps (default: the file's '# GPS week N' line)")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--imu-mounting-rpy-deg", ro->mounting_rpy_deg,
                  "recorded logs: sensor to body rotation as roll,pitch,yaw in degrees (f_b = C f_s, Groves' Euler_to_CTM)")
      ->expected(3)
      ->delimiter(',');
  cmd->add_option("--imu-time-offset", ro->time_offset_s, "recorded logs: seconds added to every stamp");
  cmd->add_option("--status-period", ro->status_period_s, "recorded logs: seconds between vehicle/status reports")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->callback([&registry, opt, truth_rate, ro, cmd] {
    ro->clock_given = cmd->count("--clock") > 0;
    ro->replay_speed_given = cmd->count("--replay-speed") > 0;
    registry.action = [opt, truth_rate, ro] {
      try {
        if (ro->source != "sim") return run_imu_replay(*opt, *ro);
        if (opt->scenario.empty()) {
          std::fprintf(stderr, "sensors: --source sim needs --scenario\n");
          return 2;
        }
        return run_sensors(*opt, *truth_rate);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sensors: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
