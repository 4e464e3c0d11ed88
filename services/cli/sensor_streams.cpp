#include "sensor_streams.hpp"

#include <cmath>
#include <stdexcept>

#include "coopnav/sim_live/sources.hpp"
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
  out.streams =
      sim_live::sensor_streams(ctx.scenario, ctx.streams, ctx.t0_gps_ns, opt.vehicle, truth_rate_hz);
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
