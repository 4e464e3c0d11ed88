#include "coopnav/services/monitor/node.hpp"

#include <algorithm>
#include <mutex>

#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"

namespace coopnav::monitor_service {
namespace {

std::array<double, 3> vec(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

FixStatus to_core(v1::FixStatus s) {
  switch (s) {
    case v1::FIX_STATUS_SINGLE:
      return FixStatus::single;
    case v1::FIX_STATUS_DGPS:
      return FixStatus::dgps;
    case v1::FIX_STATUS_FLOAT:
      return FixStatus::float_solution;
    case v1::FIX_STATUS_FIXED:
      return FixStatus::fixed;
    default:
      return FixStatus::none;
  }
}

NavInput to_core(const v1::NavState& m) {
  NavInput n;
  n.t_gps_ns = m.header().t_gps_ns();
  n.deputies_used.assign(m.deputies_used().begin(), m.deputies_used().end());
  n.error_variances.assign(m.error_covariance().values().begin(), m.error_covariance().values().end());
  n.heading_rad = m.attitude().heading_rad();
  n.accel_bias_b_mps2 = vec(m.accel_bias_b_mps2());
  n.gyro_bias_b_radps = vec(m.gyro_bias_b_radps());
  n.imu_samples = m.imu_samples();
  // Per-deputy fused counts, and what never reached the filter ("bus" and "input" sources).
  for (const auto& src : m.sources()) {
    if (src.source().rfind("coop/", 0) == 0) {
      n.fused.emplace_back(src.source().substr(5), src.accepted());
    } else if (src.source() == "bus" || src.source() == "input") {
      for (const auto& r : src.rejected())
        n.not_fused.emplace_back(src.source() + "/" + r.reason(), r.count());
    }
  }
  return n;
}

TruthInput to_core(const v1::SimTruth& m) {
  return TruthInput{m.header().t_gps_ns(), m.attitude().heading_rad(), vec(m.accel_bias_b_mps2()),
                    vec(m.gyro_bias_b_radps())};
}

StatusInput to_core(const v1::VehicleStatus& m) {
  StatusInput s;
  s.service = m.service();
  switch (m.state()) {
    case v1::SERVICE_STATE_STARTING:
      s.state = ServiceState::starting;
      break;
    case v1::SERVICE_STATE_RUNNING:
      s.state = ServiceState::running;
      break;
    case v1::SERVICE_STATE_DEGRADED:
      s.state = ServiceState::degraded;
      break;
    case v1::SERVICE_STATE_STOPPING:
      s.state = ServiceState::stopping;
      break;
    default:
      s.state = ServiceState::unspecified;
      break;
  }
  switch (m.role()) {
    case v1::VEHICLE_ROLE_CHIEF:
      s.role = Role::chief;
      break;
    case v1::VEHICLE_ROLE_DEPUTY:
      s.role = Role::deputy;
      break;
    case v1::VEHICLE_ROLE_GROUND:
      s.role = Role::ground;
      break;
    default:
      s.role = Role::unspecified;
      break;
  }
  s.phase = m.phase();
  s.phase_since_gps_ns = m.phase_since_gps_ns();
  for (const auto& r : m.rejections()) s.rejections.emplace_back(r.reason(), r.count());
  s.heartbeat_period_ns = std::max<std::int64_t>(0, m.heartbeat_period_ns());
  return s;
}

LeaveReason to_core(bus::LeftReason r) {
  switch (r) {
    case bus::LeftReason::none:
      return LeaveReason::none;
    case bus::LeftReason::writer_gone:
      return LeaveReason::writer_gone;
    case bus::LeftReason::liveliness_lost:
      return LeaveReason::liveliness_lost;
    case bus::LeftReason::data_timeout:
      return LeaveReason::data_timeout;
  }
  return LeaveReason::none;
}

}  // namespace

struct MonitorNode::Impl {
  bus::Bus& bus;
  MonitorCore& core;
  mutable std::mutex mutex;  // the core is called from the bus's threads and from poll()
  std::vector<std::string> topics;
  // Last: their readers are deleted before the members above.
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix;
  std::unique_ptr<bus::Subscription<v1::CdgnssBaseline>> baseline;
  std::unique_ptr<bus::Subscription<v1::VisionLos>> los;
  std::unique_ptr<bus::Subscription<v1::NavState>> nav;
  std::unique_ptr<bus::Subscription<v1::VehicleStatus>> status;
  std::unique_ptr<bus::Subscription<v1::SimTruth>> truth;

  Impl(bus::Bus& b, MonitorCore& c, const NodeOptions& o) : bus(b), core(c) {
    core.start(bus.now_gps_ns());
    fix = subscribe<v1::GnssFix>(bus::topic::gnss_fix, Stream::fix,
                                 [this](const v1::GnssFix& m, const SampleInfo& s) {
                                   core.add_fix(s, FixInput{to_core(m.status())});
                                 });
    baseline = subscribe<v1::CdgnssBaseline>(
        bus::topic::cdgnss_baseline, Stream::baseline,
        [this](const v1::CdgnssBaseline& m, const SampleInfo& s) { core.add_baseline(s, m.deputy()); });
    los = subscribe<v1::VisionLos>(
        bus::topic::vision_los, Stream::los,
        [this](const v1::VisionLos& m, const SampleInfo& s) { core.add_los(s, m.deputy()); });
    nav = subscribe<v1::NavState>(
        bus::topic::nav_state, Stream::nav,
        [this](const v1::NavState& m, const SampleInfo& s) { core.add_nav(s, to_core(m)); });
    status = subscribe<v1::VehicleStatus>(
        bus::topic::vehicle_status, Stream::status,
        [this](const v1::VehicleStatus& m, const SampleInfo& s) { core.add_status(s, to_core(m)); });
    if (o.subscribe_truth) {
      truth = subscribe<v1::SimTruth>(
          bus::topic::sim_truth, Stream::truth,
          [this](const v1::SimTruth& m, const SampleInfo& s) { core.add_truth(s, to_core(m)); });
    }
  }

  template <class Msg, class F>
  std::unique_ptr<bus::Subscription<Msg>> subscribe(std::string_view topic, Stream stream, F add) {
    topics.emplace_back(topic);
    auto on_sample = [this, add](const Msg& m, const bus::SampleMeta& meta) {
      const SampleInfo s{meta.vehicle, meta.subject, meta.seq, meta.stamp_ns, bus.now_gps_ns()};
      std::lock_guard lock(mutex);
      add(m, s);
    };
    auto on_peer = [this, stream](const bus::PeerEvent& e) {
      std::lock_guard lock(mutex);
      core.add_peer(PeerInput{e.vehicle, stream, e.topic, e.change == bus::PeerChange::joined,
                              to_core(e.reason), e.t_gps_ns});
    };
    return std::make_unique<bus::Subscription<Msg>>(bus, topic, on_sample, on_peer);
  }
};

MonitorNode::MonitorNode(bus::Bus& bus, MonitorCore& core, NodeOptions options)
    : impl_(std::make_unique<Impl>(bus, core, options)) {}
MonitorNode::~MonitorNode() = default;

std::vector<Report> MonitorNode::poll(std::int64_t now_gps_ns) {
  std::lock_guard lock(impl_->mutex);
  return impl_->core.step(now_gps_ns);
}

void MonitorNode::inspect(const std::function<void(const MonitorCore&)>& f) const {
  std::lock_guard lock(impl_->mutex);
  f(impl_->core);
}

std::vector<std::string> MonitorNode::subscribed_topics() const { return impl_->topics; }

ReasonCounts MonitorNode::all_rejections() const {
  ReasonCounts all;
  {
    std::lock_guard lock(impl_->mutex);
    all = impl_->core.rejections();
  }
  for (const auto& c : impl_->bus.counters())
    for (const bus::DropReason r : bus::kDropReasons) all.add(bus::reason_id(r), c.of(r));
  return all;
}

}  // namespace coopnav::monitor_service
