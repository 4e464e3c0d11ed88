#include "coopnav/services/sensors/node.hpp"

#include <cmath>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/status_counters.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"

namespace coopnav::sensors_service {
namespace {

void set(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

}  // namespace

struct SensorsNode::Impl {
  bus::Bus& bus;
  SensorsCore& core;
  NodeOptions options;
  bus::Publisher<v1::ImuSample> imu_pub;
  bus::Publisher<v1::MagSample> mag_pub;
  bus::Publisher<v1::SimTruth> truth_pub;
  bus::Publisher<v1::VehicleStatus> status_pub;
  std::uint64_t published = 0, refused = 0;
  std::int64_t started_ns = 0, next_status_ns = 0;
  Phase status_phase = Phase::waiting;
  v1::ImuSample m;
  v1::MagSample g;
  v1::SimTruth t;

  Impl(bus::Bus& b, SensorsCore& c, NodeOptions o)
      : bus(b),
        core(c),
        options(std::move(o)),
        imu_pub(b, bus::topic::imu),
        mag_pub(b, bus::topic::mag),
        truth_pub(b, bus::topic::sim_truth),
        status_pub(b, bus::topic::vehicle_status) {}

  void count(bus::PublishResult r) {
    if (r == bus::PublishResult::ok)
      ++published;
    else
      ++refused;
  }

  void publish(const ImuOut& s) {
    m.Clear();
    m.mutable_header()->set_t_gps_ns(s.t_gps_ns);
    m.mutable_header()->set_source(options.imu_source);
    set(m.mutable_rates()->mutable_angular_rate_b_radps(), s.angular_rate_b_radps);
    set(m.mutable_rates()->mutable_specific_force_b_mps2(), s.specific_force_b_mps2);
    m.set_interval_ns(s.interval_ns);
    m.set_temperature_c(std::nan(""));
    m.set_sensor_counter(s.sensor_counter);
    count(imu_pub.publish(m));
  }

  void publish(const MagOut& s) {
    g.Clear();
    g.mutable_header()->set_t_gps_ns(s.t_gps_ns);
    g.mutable_header()->set_source(options.mag_source);
    g.set_has_heading(true);
    g.set_magnetic_heading_rad(s.heading_rad);
    g.set_magnetic_heading_sigma_rad(s.heading_sigma_rad);
    g.set_temperature_c(std::nan(""));
    g.set_sensor_counter(s.sensor_counter);
    count(mag_pub.publish(g));
  }

  void publish(const TruthOut& x) {
    t.Clear();
    t.mutable_header()->set_t_gps_ns(x.t_gps_ns);
    t.mutable_header()->set_source("sim");
    t.set_scenario(options.truth_scenario);
    t.set_seed(options.truth_seed);
    t.mutable_position()->set_lat_rad(x.lat_rad);
    t.mutable_position()->set_lon_rad(x.lon_rad);
    t.mutable_position()->set_height_m(x.height_m);
    set(t.mutable_v_ned_mps(), x.v_ned_mps);
    set(t.mutable_a_ned_mps2(), x.a_ned_mps2);
    t.mutable_q_nb()->set_w(x.q_nb.w());
    t.mutable_q_nb()->set_x(x.q_nb.x());
    t.mutable_q_nb()->set_y(x.q_nb.y());
    t.mutable_q_nb()->set_z(x.q_nb.z());
    t.mutable_attitude()->set_heading_rad(x.euler_321_rad.x());
    t.mutable_attitude()->set_pitch_rad(x.euler_321_rad.y());
    t.mutable_attitude()->set_roll_rad(x.euler_321_rad.z());
    set(t.mutable_angular_rate_b_radps(), x.omega_ib_b_radps);
    set(t.mutable_specific_force_b_mps2(), x.specific_force_b_mps2);
    if (x.has_biases) {
      set(t.mutable_accel_bias_b_mps2(), x.accel_bias_b_mps2);
      set(t.mutable_gyro_bias_b_radps(), x.gyro_bias_b_radps);
      t.set_clock_bias_m(x.clock_bias_m);
      t.set_clock_drift_mps(x.clock_drift_mps);
    }
    count(truth_pub.publish(t));
  }
};

SensorsNode::SensorsNode(bus::Bus& bus, SensorsCore& core, NodeOptions options)
    : impl_(std::make_unique<Impl>(bus, core, std::move(options))) {}
SensorsNode::~SensorsNode() = default;

std::size_t SensorsNode::poll(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  if (s.started_ns == 0) s.started_ns = now_gps_ns;
  const std::uint64_t before = s.published;
  const Due due = s.core.step(now_gps_ns);
  for (const ImuOut& x : due.imu) s.publish(x);
  for (const MagOut& x : due.mag) s.publish(x);
  for (const TruthOut& x : due.truth) s.publish(x);
  if (now_gps_ns >= s.next_status_ns || s.core.phase() != s.status_phase) publish_status(now_gps_ns);
  return static_cast<std::size_t>(s.published - before);
}

void SensorsNode::publish_status(std::int64_t now_gps_ns, bool stopping) {
  Impl& s = *impl_;
  v1::VehicleStatus status;
  status.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_gps_ns));
  status.mutable_header()->set_source("sensors");
  status.set_service("sensors");
  const Phase p = s.core.phase();
  status.set_state(stopping                ? v1::SERVICE_STATE_STOPPING
                   : p == Phase::streaming ? v1::SERVICE_STATE_RUNNING
                                           : v1::SERVICE_STATE_STARTING);
  status.set_software_version(s.options.software_version);
  status.set_dds_vendor(std::string(bus::to_string(s.bus.vendor())));
  status.set_uptime_ns(now_gps_ns - s.started_ns);
  status.set_heartbeat_period_ns(static_cast<std::int64_t>(s.options.status_interval_s * 1e9));
  bus::fill_status_counters(s.bus.counters(), status);
  status.set_phase(std::string(to_string(p)));
  status.set_phase_since_gps_ns(s.core.phase_since_gps_ns());
  for (const auto& [id, n] : s.core.rejections()) {
    if (n == 0) continue;
    auto* r = status.add_rejections();
    r->set_reason(id);
    r->set_count(n);
  }
  for (const std::string& line : s.options.status_messages) status.add_messages(line);
  status.add_messages("published: " + std::to_string(s.core.handed_out_imu()) + " imu, " +
                      std::to_string(s.core.handed_out_mag()) + " mag, " +
                      std::to_string(s.core.handed_out_truth()) + " truth samples");
  s.status_pub.publish(status, "sensors");
  s.status_phase = p;
  s.next_status_ns = now_gps_ns + static_cast<std::int64_t>(s.options.status_interval_s * 1e9);
}

std::uint64_t SensorsNode::published() const { return impl_->published; }
std::uint64_t SensorsNode::refused_by_bus() const { return impl_->refused; }

}  // namespace coopnav::sensors_service
