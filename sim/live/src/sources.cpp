#include "coopnav/sim_live/sources.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "coopnav/vision/azel.hpp"

namespace coopnav::sim_live {
namespace {

void set(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

// Upper triangle, row by row: nn ne nd ee ed dd.
void set(v1::Covariance3* out, const Eigen::Matrix3d& P) {
  out->clear_upper();
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) out->add_upper(P(r, c));
}

}  // namespace

std::int64_t gps_ns_at(std::int64_t t0_gps_ns, double t_s) {
  return t0_gps_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

sensors_service::Streams sensor_streams(const sim::Scenario& s, const sim::SensorStreams& streams,
                                        std::int64_t t0_gps_ns, const std::string& vehicle,
                                        double truth_rate_hz) {
  const sim::VehicleSpec* me = nullptr;
  for (const auto& v : s.vehicles)
    if (v.id == vehicle) me = &v;
  if (me == nullptr) throw std::invalid_argument("vehicle '" + vehicle + "' is not in scenario " + s.name);
  if (!(truth_rate_hz > 0.0)) throw std::invalid_argument("the truth rate must be > 0 Hz");
  const bool chief = me->role == sim::Role::chief;
  sensors_service::Streams out;
  const auto& imu = streams.imu;
  if (chief) {  // the sim library models the chief's sensors; a deputy publishes its truth only
    const auto interval_ns = static_cast<std::uint64_t>(std::llround(1e9 / s.imu.rate_hz));
    for (std::size_t i = 0; i < imu.size(); ++i)
      out.imu.push_back({gps_ns_at(t0_gps_ns, imu[i].t_s), imu[i].specific_force_b_mps2,
                         imu[i].angular_rate_b_radps, interval_ns, i});
    const double sigma_rad = s.magnetometer.filter_sigma_deg * (std::numbers::pi / 180.0);
    for (std::size_t i = 0; i < streams.heading.size(); ++i)
      out.mag.push_back(
          {gps_ns_at(t0_gps_ns, streams.heading[i].t_s), streams.heading[i].heading_rad, sigma_rad, i});
  }
  const double dt_s = 1.0 / truth_rate_hz;
  std::size_t i_bias = 0;  // true biases follow the IMU stream
  for (int k = 0; k * dt_s <= s.duration_s; ++k) {
    const double t_s = k * dt_s;
    const sim::TruthState x = sim::truth_at(*me->path, s.origin, t_s);
    sensors_service::TruthOut t;
    t.t_gps_ns = gps_ns_at(t0_gps_ns, t_s);
    t.lat_rad = x.lat_rad;
    t.lon_rad = x.lon_rad;
    t.height_m = x.height_m;
    t.v_ned_mps = x.v_ned_mps;
    t.a_ned_mps2 = x.a_ned_mps2;
    t.q_nb = x.q_nb;
    t.euler_321_rad = x.euler_321_rad;
    t.omega_ib_b_radps = x.omega_ib_b_radps;
    t.specific_force_b_mps2 = x.specific_force_b_mps2;
    if (chief && !imu.empty()) {
      while (i_bias + 1 < imu.size() && imu[i_bias + 1].t_s <= t_s) ++i_bias;
      t.has_biases = true;
      t.accel_bias_b_mps2 = imu[i_bias].true_accel_bias_b_mps2;
      t.gyro_bias_b_radps = imu[i_bias].true_gyro_bias_b_radps;
      t.clock_bias_m = streams.true_receiver_clock_bias_m0 + s.gnss.receiver_clock_drift_mps * t_s;
      t.clock_drift_mps = s.gnss.receiver_clock_drift_mps;
    }
    out.truth.push_back(t);
  }
  return out;
}

// ---------------------------------------------------------------- GNSS

struct MeasurementLevelGnss::Impl {
  Impl(bus::Bus& bus, const sim::Scenario& s, const sim::SensorStreams& st, std::int64_t t0)
      : epochs(st.gnss), t0_gps_ns(t0), sigma_m(s.gnss.pseudorange_sigma_m), raw(bus, bus::topic::gnss_raw) {}
  const std::vector<sim::PseudorangeEpoch>& epochs;
  std::int64_t t0_gps_ns;
  double sigma_m;
  bus::Publisher<v1::GnssRawEpoch> raw;
  std::size_t next = 0;
  std::uint64_t published = 0;
  v1::GnssRawEpoch msg;
};

MeasurementLevelGnss::MeasurementLevelGnss(bus::Bus& bus, const sim::Scenario& s,
                                           const sim::SensorStreams& streams, std::int64_t t0_gps_ns)
    : impl_(std::make_unique<Impl>(bus, s, streams, t0_gps_ns)) {}
MeasurementLevelGnss::~MeasurementLevelGnss() = default;
std::uint64_t MeasurementLevelGnss::published() const { return impl_->published; }

std::size_t MeasurementLevelGnss::step(std::int64_t now_gps_ns) {
  Impl& m = *impl_;
  std::size_t n = 0;
  for (; m.next < m.epochs.size(); ++m.next) {
    const sim::PseudorangeEpoch& e = m.epochs[m.next];
    const std::int64_t t_ns = gps_ns_at(m.t0_gps_ns, e.t_s);
    if (t_ns > now_gps_ns) break;
    v1::GnssRawEpoch& epoch = m.msg;
    epoch.Clear();
    epoch.mutable_header()->set_t_gps_ns(t_ns);
    epoch.mutable_header()->set_source("sim-gnss");
    epoch.set_receiver_index(2);
    epoch.set_receiver_model("coopnav sim (measurement level)");
    for (const auto& p : e.satellites) {
      auto* sat = epoch.add_satellites();
      sat->mutable_satellite()->set_constellation(v1::CONSTELLATION_GPS);
      sat->mutable_satellite()->set_prn(static_cast<std::uint32_t>(p.prn));
      auto* sig = sat->add_signals();
      sig->set_rtklib_code(1);
      sig->set_rinex_code("1C");
      sig->set_pseudorange_m(p.pseudorange_m);
      sig->set_pseudorange_sigma_m(m.sigma_m);
      sig->set_cn0_dbhz(45.0);
    }
    if (m.raw.publish(epoch) == bus::PublishResult::ok) {
      ++m.published;
      ++n;
    }
  }
  return n;
}

// ---------------------------------------------------------------- cooperative halves

struct MeasurementLevelCooperative::Impl {
  Impl(bus::Bus& bus, const sim::SensorStreams& st, std::int64_t t0, Options o)
      : coop(st.cooperative),
        t0_gps_ns(t0),
        options(std::move(o)),
        baseline_pub(bus, bus::topic::cdgnss_baseline),
        los_pub(bus, bus::topic::vision_los) {}
  const std::vector<sim::CooperativeMeasurement>& coop;  // in delivery order
  std::int64_t t0_gps_ns;
  Options options;
  bus::Publisher<v1::CdgnssBaseline> baseline_pub;
  bus::Publisher<v1::VisionLos> los_pub;
  std::size_t next = 0;
  std::uint64_t baselines = 0, lines_of_sight = 0, absent = 0, frame = 0;
  v1::CdgnssBaseline b;
  v1::VisionLos l;
};

MeasurementLevelCooperative::MeasurementLevelCooperative(bus::Bus& bus, const sim::SensorStreams& streams,
                                                         std::int64_t t0_gps_ns, Options options)
    : impl_(std::make_unique<Impl>(bus, streams, t0_gps_ns, std::move(options))) {}
MeasurementLevelCooperative::~MeasurementLevelCooperative() = default;
std::uint64_t MeasurementLevelCooperative::baselines() const { return impl_->baselines; }
std::uint64_t MeasurementLevelCooperative::lines_of_sight() const { return impl_->lines_of_sight; }
std::uint64_t MeasurementLevelCooperative::absent() const { return impl_->absent; }

std::size_t MeasurementLevelCooperative::step(std::int64_t now_gps_ns) {
  Impl& m = *impl_;
  std::size_t n = 0;
  // The stream is in order of delivery (t_s + latency), so that of t_s + delay for a fixed delay
  // only when the scenario's latency is the same for every epoch, as it is.
  for (; m.next < m.coop.size(); ++m.next) {
    const sim::CooperativeMeasurement& c = m.coop[m.next];
    const std::int64_t t_ns = gps_ns_at(m.t0_gps_ns, c.t_s);
    if (t_ns + m.options.delay_ns > now_gps_ns) break;
    if (m.options.present && !m.options.present(c.deputy_id, t_ns)) {
      ++m.absent;
      continue;
    }
    if (m.options.baselines) {
      v1::CdgnssBaseline& b = m.b;
      b.Clear();
      b.mutable_header()->set_t_gps_ns(t_ns);
      b.mutable_header()->set_source("cdgnss");
      b.set_deputy(c.deputy_id);
      set(b.mutable_r_sd_ned_m(), c.r_sd_ned_m);
      set(b.mutable_r_sd_cov_ned_m2(), c.cov_r_sd_ned_m2);
      b.set_status(v1::FIX_STATUS_FIXED);
      b.set_fix_ratio(1.0);
      b.set_mode("moving-base (measurement level)");
      if (m.baseline_pub.publish(b, c.deputy_id) == bus::PublishResult::ok) {
        ++m.baselines;
        ++n;
      }
    }
    if (m.options.lines_of_sight) {
      v1::VisionLos& l = m.l;
      l.Clear();
      l.mutable_header()->set_t_gps_ns(t_ns);
      l.mutable_header()->set_source("sim-camera");
      l.set_deputy(c.deputy_id);
      l.set_camera(m.options.camera);
      set(l.mutable_u_los_c(), vision::crf_from_azel({c.az_rad, c.el_rad}));  // eq. (9) inverted
      l.set_azimuth_rad(c.az_rad);
      l.set_elevation_rad(c.el_rad);
      for (const double v : {c.cov_azel_rad2(0, 0), c.cov_azel_rad2(0, 1), c.cov_azel_rad2(1, 1)})
        l.mutable_azel_cov_rad2()->add_upper(v);
      l.set_score(1.0);
      l.set_track_state(v1::TRACK_STATE_TRACKED);
      l.set_frame_index(++m.frame);
      if (m.los_pub.publish(l, c.deputy_id) == bus::PublishResult::ok) {
        ++m.lines_of_sight;
        ++n;
      }
    }
  }
  return n;
}

}  // namespace coopnav::sim_live
