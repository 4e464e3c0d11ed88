// coopnav sensors: the simulated IMU and magnetometer of one vehicle -> coopnav/imu,
// coopnav/mag, and its truth -> coopnav/sim/truth, paced by the run clock. The sim library
// models the chief's sensors; a deputy publishes its truth only. A real IMU driver would
// replace this process and publish the same two topics.
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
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

}  // namespace

void add_sensors_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<swarm::ServiceOptions>();
  auto truth_rate = std::make_shared<double>(10.0);
  CLI::App* cmd = app.add_subcommand("sensors", "simulated IMU and magnetometer of a vehicle -> imu, mag, sim/truth");
  swarm::add_service_options(*cmd, *opt);
  cmd->add_option("--truth-rate", *truth_rate, "sim/truth rate, Hz")->check(CLI::Range(0.1, 200.0));
  cmd->callback([&registry, opt, truth_rate] {
    registry.action = [opt, truth_rate] {
      try {
        return run_sensors(*opt, *truth_rate);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sensors: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
