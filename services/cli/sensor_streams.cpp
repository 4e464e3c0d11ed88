#include "sensor_streams.hpp"

#include <cmath>
#include <stdexcept>

#include "coopnav/sim/trajectory.hpp"
#include "imu_log.hpp"

namespace coopnav::cli {

SimulatedSensors simulated_sensor_streams(const swarm::ServiceOptions& opt, double truth_rate_hz) {
  const swarm::SimContext ctx = swarm::load_sim(opt, true);
  const sim::VehicleSpec* me = nullptr;
  for (const auto& v : ctx.scenario.vehicles)
    if (v.id == opt.vehicle) me = &v;
  if (me == nullptr)
    throw std::runtime_error("vehicle '" + opt.vehicle + "' is not in scenario " + opt.scenario);
  SimulatedSensors out;
  out.clock = ctx.clock;
  out.chief = me->role == sim::Role::chief;
  out.end_gps_ns = ctx.gps_ns_at(ctx.scenario.duration_s);
  out.scenario_name = ctx.scenario.name;
  out.seed = ctx.seed;
  sensors_service::Streams& s = out.streams;
  const auto& imu = ctx.streams.imu;
  if (out.chief) {  // the sim library models the chief's sensors; a deputy publishes its truth only
    const auto interval_ns = static_cast<std::uint64_t>(std::llround(1e9 / ctx.scenario.imu.rate_hz));
    for (std::size_t i = 0; i < imu.size(); ++i)
      s.imu.push_back({ctx.gps_ns_at(imu[i].t_s), imu[i].specific_force_b_mps2, imu[i].angular_rate_b_radps,
                       interval_ns, i});
    const double sigma_rad = ctx.scenario.magnetometer.filter_sigma_deg * swarm::kDeg;
    for (std::size_t i = 0; i < ctx.streams.heading.size(); ++i)
      s.mag.push_back(
          {ctx.gps_ns_at(ctx.streams.heading[i].t_s), ctx.streams.heading[i].heading_rad, sigma_rad, i});
  }
  const double dt_s = 1.0 / truth_rate_hz;
  std::size_t i_bias = 0;  // true biases follow the IMU stream
  for (int k = 0; k * dt_s <= ctx.scenario.duration_s; ++k) {
    const double t_s = k * dt_s;
    const sim::TruthState x = sim::truth_at(*me->path, ctx.scenario.origin, t_s);
    sensors_service::TruthOut t;
    t.t_gps_ns = ctx.gps_ns_at(t_s);
    t.lat_rad = x.lat_rad;
    t.lon_rad = x.lon_rad;
    t.height_m = x.height_m;
    t.v_ned_mps = x.v_ned_mps;
    t.a_ned_mps2 = x.a_ned_mps2;
    t.q_nb = x.q_nb;
    t.euler_321_rad = x.euler_321_rad;
    t.omega_ib_b_radps = x.omega_ib_b_radps;
    t.specific_force_b_mps2 = x.specific_force_b_mps2;
    if (out.chief && !imu.empty()) {
      while (i_bias + 1 < imu.size() && imu[i_bias + 1].t_s <= t_s) ++i_bias;
      t.has_biases = true;
      t.accel_bias_b_mps2 = imu[i_bias].true_accel_bias_b_mps2;
      t.gyro_bias_b_radps = imu[i_bias].true_gyro_bias_b_radps;
      t.clock_bias_m =
          ctx.streams.true_receiver_clock_bias_m0 + ctx.scenario.gnss.receiver_clock_drift_mps * t_s;
      t.clock_drift_mps = ctx.scenario.gnss.receiver_clock_drift_mps;
    }
    s.truth.push_back(t);
  }
  return out;
}

LoggedImu logged_imu_stream(const std::string& path, int week, const std::vector<double>& rpy_deg,
                            double time_offset_s) {
  ImuLogOptions lo;
  lo.gps_week = week;
  lo.C_bs = sensor_to_body_from_rpy_deg(rpy_deg.at(0), rpy_deg.at(1), rpy_deg.at(2));
  lo.time_offset_s = time_offset_s;
  const ImuLog log = read_imu_log(path, lo);
  const ImuLogCounters& c = log.counters;
  if (log.samples.empty())
    throw std::runtime_error(path + ": no IMU sample in the file (" + log.first_rejection + ")");
  LoggedImu out;
  out.gps_week = log.gps_week;
  out.first_gps_ns = log.samples.front().t_gps_ns;
  out.last_gps_ns = log.samples.back().t_gps_ns;
  out.first_rejection = log.first_rejection;
  out.counters_text =
      "imu log: " + std::to_string(c.lines) + " lines, " + std::to_string(c.samples) + " samples, " +
      std::to_string(c.rejected()) + " rejected: " + std::to_string(c.malformed) + " malformed, " +
      std::to_string(c.non_finite) + " non-finite, " + std::to_string(c.backwards) + " backwards";
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    const ImuLogSample& s = log.samples[i];
    // The interval since the previous sample of the log (the rate of a logged IMU is irregular).
    const std::uint64_t interval =
        i > 0 ? static_cast<std::uint64_t>(s.t_gps_ns - log.samples[i - 1].t_gps_ns) : 0;
    out.streams.imu.push_back(
        {s.t_gps_ns, s.specific_force_b_mps2, s.angular_rate_b_radps, interval, s.sensor_counter});
  }
  return out;
}

}  // namespace coopnav::cli
