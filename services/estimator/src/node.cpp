#include "coopnav/services/estimator/node.hpp"

#include <cmath>
#include <optional>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/status_counters.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/estimator/error_state.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"

namespace coopnav::estimator_service {
namespace {

// nav/state's covariance labels, in the error-state order.
constexpr const char* kErrorStateLabels[] = {"dlat",  "dlon",  "dh",    "dvn",        "dve",        "dvd",
                                             "rho_n", "rho_e", "rho_d", "dba_x",      "dba_y",      "dba_z",
                                             "dbg_x", "dbg_y", "dbg_z", "clock_bias", "clock_drift"};
static_assert(std::size(kErrorStateLabels) == estimator::kErrorStateDim);

Eigen::Vector3d vec(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

void set(v1::Vector3* v, const Eigen::Vector3d& e) {
  v->set_x(e.x());
  v->set_y(e.y());
  v->set_z(e.z());
}

// Sigma of each axis of a Covariance3 (upper triangle nn ne nd ee ed dd); nullopt when absent.
std::optional<Eigen::Vector3d> diagonal_sigmas(const v1::Covariance3& c) {
  if (c.upper_size() != 6) return std::nullopt;
  const Eigen::Vector3d d(c.upper(0), c.upper(3), c.upper(5));
  if (!d.allFinite() || !(d.minCoeff() > 0.0)) return std::nullopt;
  return d.cwiseSqrt();
}

Eigen::Matrix3d full(const v1::Covariance3& c) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  const auto& u = c.upper();
  if (u.size() == 6) m << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
  return m;
}

estimator::ImuSample to_core(const v1::ImuSample& m) {
  estimator::ImuSample s;
  s.t_gps_ns = m.header().t_gps_ns();
  s.specific_force_b_mps2 = vec(m.rates().specific_force_b_mps2());
  s.angular_rate_b_radps = vec(m.rates().angular_rate_b_radps());
  return s;
}

MagInput to_core(const v1::MagSample& m) {
  MagInput g;
  g.t_gps_ns = m.header().t_gps_ns();
  g.has_heading = m.has_heading();
  g.heading_rad = m.magnetic_heading_rad();
  g.heading_sigma_rad = m.magnetic_heading_sigma_rad();
  g.field_b_nt = vec(m.field_b_nt());
  const auto sig = diagonal_sigmas(m.field_cov_nt2());
  g.field_sigma_nt = sig ? sig->mean() : 0.0;
  return g;
}

FixInput to_core(const v1::GnssFix& m) {
  FixInput f;
  f.t_gps_ns = m.header().t_gps_ns();
  f.has_solution = m.status() != v1::FIX_STATUS_NONE;
  f.solver = m.solver();
  f.lat_rad = m.position().lat_rad();
  f.lon_rad = m.position().lon_rad();
  f.height_m = m.position().height_m();
  f.position_sigma_ned_m = diagonal_sigmas(m.position_cov_ned_m2());
  if (m.has_v_ned_mps()) f.v_ned_mps = vec(m.v_ned_mps());
  f.velocity_sigma_ned_mps = diagonal_sigmas(m.velocity_cov_ned_m2ps2());
  for (const auto& c : m.clocks()) {
    if (c.constellation() != v1::CONSTELLATION_GPS || !std::isfinite(c.bias_m())) continue;
    f.gps_clock_bias_m = c.bias_m();
    if (c.bias_sigma_m() > 0.0 && std::isfinite(c.bias_sigma_m()))
      f.gps_clock_bias_sigma_m = c.bias_sigma_m();
  }
  f.clock_drift_mps = m.clock_drift_mps();
  return f;
}

SimulatedEpoch to_simulated(const v1::GnssRawEpoch& e) {
  SimulatedEpoch out;
  out.t_gps_ns = e.header().t_gps_ns();
  for (const auto& s : e.satellites()) {
    if (s.satellite().constellation() != v1::CONSTELLATION_GPS || s.signals_size() == 0) {
      ++out.unusable;
      continue;
    }
    out.satellites.push_back(SimulatedPseudorange{static_cast<int>(s.satellite().prn()),
                                                  s.signals(0).pseudorange_m(),
                                                  s.signals(0).pseudorange_sigma_m()});
  }
  return out;
}

BaselineInput to_core(const v1::CdgnssBaseline& m) {
  return BaselineInput{m.deputy(), m.header().t_gps_ns(), vec(m.r_sd_ned_m()), full(m.r_sd_cov_ned_m2())};
}

LosInput to_core(const v1::VisionLos& m) {
  LosInput l;
  l.deputy = m.deputy();
  l.t_gps_ns = m.header().t_gps_ns();
  l.az_rad = m.azimuth_rad();
  l.el_rad = m.elevation_rad();
  const auto& c = m.azel_cov_rad2().upper();
  if (c.size() == 3) l.cov_azel_rad2 << c[0], c[1], c[1], c[2];
  return l;
}

void add_reason(v1::SourceStatistics* s, std::string_view reason, std::uint64_t n) {
  if (n == 0) return;
  auto* rc = s->add_rejected();
  rc->set_reason(std::string(reason));
  rc->set_count(n);
}

}  // namespace

void to_message(const NavOutput& o, v1::NavState& out) {
  const estimator::NavState& x = o.x;
  out.Clear();
  out.mutable_header()->set_t_gps_ns(o.t_gps_ns);
  out.mutable_header()->set_source("estimator");
  out.set_mode(o.aligning ? v1::NAV_MODE_ALIGNING : v1::NAV_MODE_NAVIGATING);
  out.mutable_position()->set_lat_rad(x.lat_rad);
  out.mutable_position()->set_lon_rad(x.lon_rad);
  out.mutable_position()->set_height_m(x.height_m);
  set(out.mutable_v_ned_mps(), x.v_ned_mps);
  out.mutable_q_nb()->set_w(x.q_nb.w());
  out.mutable_q_nb()->set_x(x.q_nb.x());
  out.mutable_q_nb()->set_y(x.q_nb.y());
  out.mutable_q_nb()->set_z(x.q_nb.z());
  const Eigen::Vector3d e = estimator::euler_321_rad(x.q_nb);
  out.mutable_attitude()->set_heading_rad(e.x());
  out.mutable_attitude()->set_pitch_rad(e.y());
  out.mutable_attitude()->set_roll_rad(e.z());
  set(out.mutable_accel_bias_b_mps2(), x.accel_bias_b_mps2);
  set(out.mutable_gyro_bias_b_radps(), x.gyro_bias_b_radps);
  out.set_clock_bias_m(x.clock_bias_m);
  out.set_clock_drift_mps(x.clock_drift_mps);
  // The covariance diagonal (rows x 1); labels in the error-state order.
  auto* cov = out.mutable_error_covariance();
  cov->set_rows(static_cast<std::uint32_t>(o.error_variances.size()));
  cov->set_cols(1);
  for (Eigen::Index i = 0; i < o.error_variances.size(); ++i) cov->add_values(o.error_variances[i]);
  for (const char* label : kErrorStateLabels) out.add_error_state_labels(label);
  for (const auto& d : o.deputies_used) out.add_deputies_used(d);
  out.set_cooperation_enabled(true);
}

struct EstimatorNode::Impl {
  bus::Bus& bus;
  EstimatorCore& core;
  NodeOptions options;
  bool simulated = false;
  bus::Subscription<v1::ImuSample> imu;
  bus::Subscription<v1::MagSample> mag;
  bus::Subscription<v1::GnssRawEpoch> raw;
  bus::Subscription<v1::CdgnssBaseline> baseline;
  bus::Subscription<v1::VisionLos> los;
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix;
  std::unique_ptr<bus::Subscription<v1::GnssEphemeris>> ephemeris;
  std::unique_ptr<bus::Publisher<v1::NavState>> nav_pub;
  std::unique_ptr<bus::Publisher<v1::VehicleStatus>> status_pub;
  std::vector<v1::NavState> published_now;
  std::uint64_t published = 0;
  std::int64_t next_status_ns = 0, started_ns = 0;
  Phase status_phase = Phase::waiting_for_imu;
  bool status_sent = false;
  ReasonCounts output_faults;
  std::string output_message;
  bool output_failing = false;

  Impl(bus::Bus& b, EstimatorCore& c, NodeOptions o)
      : bus(b),
        core(c),
        options(std::move(o)),
        simulated(c.config().pseudoranges == PseudorangeSource::simulated),
        imu(b, bus::topic::imu, {}, {}, 16384),
        mag(b, bus::topic::mag),
        raw(b, bus::topic::gnss_raw),
        baseline(b, bus::topic::cdgnss_baseline),
        los(b, bus::topic::vision_los) {
    if (options.publish) {
      nav_pub = std::make_unique<bus::Publisher<v1::NavState>>(b, bus::topic::nav_state);
      status_pub = std::make_unique<bus::Publisher<v1::VehicleStatus>>(b, bus::topic::vehicle_status);
    }
    if (!c.config().initial_state)
      fix = std::make_unique<bus::Subscription<v1::GnssFix>>(b, bus::topic::gnss_fix);
    if (!simulated)
      ephemeris = std::make_unique<bus::Subscription<v1::GnssEphemeris>>(b, bus::topic::gnss_ephemeris);
  }

  void drain() {
    if (ephemeris) {
      while (auto m = ephemeris->take()) {
        std::string why;
        if (m->subject.rfind("iono/", 0) == 0) {
          if (const auto p = services::ionosphere_utc_from_message(m->message, &why))
            core.add_ionosphere(*p);
          else
            core.refuse("estimator.bad_ephemeris");
        } else if (const auto e = services::from_message(m->message, &why)) {
          core.add_ephemeris(*e);
        } else {
          core.refuse("estimator.bad_ephemeris");
        }
      }
    }
    while (auto r = raw.take()) {
      if (r->vehicle != core.config().vehicle) continue;  // deputies' raw data is for the CDGNSS engine
      if (simulated) {
        core.add_simulated_epoch(r->vehicle, to_simulated(r->message));
        continue;
      }
      services::RawRejects rejects;
      std::string why;
      const auto epoch = services::from_message(r->message, rejects, &why);
      core.refuse("estimator.unusable_satellite", rejects.satellites);
      if (epoch)
        core.add_gnss_epoch(r->vehicle, *epoch);
      else
        core.refuse("estimator.bad_raw_epoch");
    }
    while (auto m = mag.take()) core.add_mag(m->vehicle, to_core(m->message));
    while (auto b = baseline.take()) core.add_baseline(b->vehicle, to_core(b->message));
    while (auto l = los.take()) core.add_los(l->vehicle, to_core(l->message));
    if (fix) {
      while (auto f = fix->take()) core.add_fix(f->vehicle, to_core(f->message));
    }
    while (auto m = imu.take()) core.add_imu(m->vehicle, to_core(m->message));
  }

  void fill_sources(v1::NavState& out) const {
    const estimator::CooperativeFilter& f = core.filter();
    std::uint64_t rejected_total = 0;
    for (int src = 0; src < static_cast<int>(estimator::Source::count); ++src) {
      const auto& c = f.counters(static_cast<estimator::Source>(src));
      auto* s = out.add_sources();
      s->set_source(estimator::to_string(static_cast<estimator::Source>(src)));
      s->set_accepted(c.fused);
      s->set_mean_nis(c.mean_nis_per_row());
      for (int r = 1; r < static_cast<int>(estimator::Reason::count); ++r) {
        const auto n = c.rejected[static_cast<std::size_t>(r)];
        add_reason(s, estimator::to_string(static_cast<estimator::Reason>(r)), n);
        rejected_total += n;
      }
    }
    for (const auto& d : f.deputies()) {
      auto* s = out.add_sources();
      s->set_source("coop/" + d.deputy_id);
      s->set_accepted(d.fused);
      s->set_last_nis(d.last_nis);
      add_reason(s, "any", d.rejected);
    }
    // What never reached the filter: "bus" (samples the bus dropped, by reason) and "input" (valid
    // samples the service refused: another vehicle's data, IMU out of order, unpaired halves).
    auto* b = out.add_sources();
    b->set_source("bus");
    std::uint64_t accepted = 0;
    for (const auto& c : bus.counters()) accepted += c.accepted;
    b->set_accepted(accepted);
    for (const bus::DropReason r : bus::kDropReasons) {
      std::uint64_t n = 0;
      for (const auto& c : bus.counters()) n += c.of(r);
      add_reason(b, bus::to_string(r), n);
    }
    auto* i = out.add_sources();
    i->set_source("input");
    for (const auto& [id, n] : core.rejections().all()) {
      const std::string_view name(id);
      add_reason(i, name.substr(name.find('.') + 1), n);
    }
    out.set_imu_samples(f.counters(estimator::Source::imu).fused);
    out.set_rejected_measurements(rejected_total);
  }

  void publish_status(std::int64_t now_ns) {
    v1::VehicleStatus status;
    status.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_ns));
    status.mutable_header()->set_source("estimator");
    status.set_service("estimator");
    status.set_role(v1::VEHICLE_ROLE_CHIEF);
    const Phase p = core.phase();
    status.set_state(p == Phase::stalled || output_failing ? v1::SERVICE_STATE_DEGRADED
                     : p == Phase::navigating              ? v1::SERVICE_STATE_RUNNING
                                                           : v1::SERVICE_STATE_STARTING);
    status.set_software_version(options.software_version);
    status.set_dds_vendor(std::string(bus::to_string(bus.vendor())));
    status.set_uptime_ns(now_ns - started_ns);
    status.set_heartbeat_period_ns(static_cast<std::int64_t>(options.status_interval_s * 1e9));
    bus::fill_status_counters(bus.counters(), status);
    status.set_phase(std::string(to_string(p)));
    status.set_phase_since_gps_ns(core.phase_since_gps_ns());
    const ReasonCounts rejections = all_rejections();
    for (const auto& [id, n] : rejections.all()) {
      auto* r = status.add_rejections();
      r->set_reason(id);
      r->set_count(n);
    }
    if (!core.waiting_for().empty()) status.add_messages("waiting: " + core.waiting_for());
    if (!output_message.empty()) status.add_messages(output_message);
    status.add_messages("published: " + std::to_string(published) + " nav/state");
    status_pub->publish(status, "estimator");
    status_phase = p;
    status_sent = true;
  }

  ReasonCounts all_rejections() const {
    ReasonCounts all = core.rejections();
    const estimator::CooperativeFilter& f = core.filter();
    for (int src = 0; src < static_cast<int>(estimator::Source::count); ++src) {
      const auto& c = f.counters(static_cast<estimator::Source>(src));
      for (int r = 1; r < static_cast<int>(estimator::Reason::count); ++r)
        all.add(filter_reason_id(static_cast<estimator::Source>(src), static_cast<estimator::Reason>(r)),
                c.rejected[static_cast<std::size_t>(r)]);
    }
    for (const auto& c : bus.counters())
      for (const bus::DropReason r : bus::kDropReasons) all.add(bus::reason_id(r), c.of(r));
    all.add(output_faults);
    return all;
  }
};

EstimatorNode::EstimatorNode(bus::Bus& bus, EstimatorCore& core, NodeOptions options)
    : impl_(std::make_unique<Impl>(bus, core, std::move(options))) {}
EstimatorNode::~EstimatorNode() = default;

const std::vector<v1::NavState>& EstimatorNode::poll(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  if (s.started_ns == 0) s.started_ns = now_gps_ns;
  s.published_now.clear();
  s.drain();
  for (const NavOutput& o : s.core.step(now_gps_ns)) {
    v1::NavState m;
    to_message(o, m);
    s.fill_sources(m);
    if (s.nav_pub && s.nav_pub->publish(m) == bus::PublishResult::ok) ++s.published;
    s.published_now.push_back(std::move(m));
  }
  if (s.status_pub &&
      (!s.status_sent || s.core.phase() != s.status_phase || now_gps_ns >= s.next_status_ns)) {
    s.publish_status(now_gps_ns);
    s.next_status_ns = now_gps_ns + static_cast<std::int64_t>(s.options.status_interval_s * 1e9);
  }
  return s.published_now;
}

void EstimatorNode::set_output_faults(const ReasonCounts& faults, std::string message, bool failing) {
  Impl& s = *impl_;
  // A new failure is told at once, not at the next periodic status.
  if (failing && !s.output_failing) s.status_sent = false;
  s.output_faults = faults;
  s.output_message = std::move(message);
  s.output_failing = failing;
}

std::vector<std::string> EstimatorNode::subscribed_topics() const {
  std::vector<std::string> t;
  for (const bus::TopicSpec* spec : {&impl_->imu.spec(), &impl_->mag.spec(), &impl_->raw.spec(),
                                     &impl_->baseline.spec(), &impl_->los.spec()})
    t.emplace_back(spec->name);
  if (impl_->fix) t.emplace_back(impl_->fix->spec().name);
  if (impl_->ephemeris) t.emplace_back(impl_->ephemeris->spec().name);
  return t;
}

std::uint64_t EstimatorNode::published() const { return impl_->published; }
ReasonCounts EstimatorNode::all_rejections() const { return impl_->all_rejections(); }

}  // namespace coopnav::estimator_service
