#include "coopnav/services/vision/node.hpp"

#include <algorithm>
#include <cstdint>
#include <deque>
#include <mutex>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/status_counters.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"

namespace coopnav::vision_service {
namespace {

v1::TrackState to_proto(vision::TrackState s) {
  switch (s) {
    case vision::TrackState::tracking:
      return v1::TRACK_STATE_TRACKED;
    case vision::TrackState::reacquired:
      return v1::TRACK_STATE_REACQUIRED;
    case vision::TrackState::coasting:
      return v1::TRACK_STATE_COASTING;
    case vision::TrackState::lost:
      return v1::TRACK_STATE_LOST;
  }
  return v1::TRACK_STATE_UNSPECIFIED;
}

// The sequence numbers of the one writer trusted per topic: a sample at or below the last one is a
// duplicate or a second writer claiming our vehicle id, and is refused. A restarted writer
// (counting from 1 again) is adopted at once when the old one was reported gone, else after
// kAdoptAfter consecutive samples of its own with none of the old writer's in between.
class SequenceGuard {
 public:
  bool accept(std::uint64_t seq) {
    if (!have_ || seq > last_) {
      have_ = true;
      last_ = seq;
      run_ = 0;
      return true;
    }
    run_ = run_ > 0 && seq == candidate_ + 1 ? run_ + 1 : 1;
    candidate_ = seq;
    if (run_ < kAdoptAfter) return false;
    last_ = seq;
    run_ = 0;
    return true;
  }
  void reset() { have_ = false; }

 private:
  static constexpr int kAdoptAfter = 20;
  bool have_ = false;
  std::uint64_t last_ = 0, candidate_ = 0;
  int run_ = 0;
};

template <class Msg>
struct Inbox {
  std::deque<Msg> queue;
  SequenceGuard guard;
};

}  // namespace

struct Node::Impl {
  Impl(const bus::Bus& b, Core& c, NodeConfig cfg)
      : bus(b),
        core(c),
        config(std::move(cfg)),
        los_pub(bus, bus::topic::vision_los),
        status_pub(bus, bus::topic::vehicle_status),
        baseline_sub(
            bus, bus::topic::cdgnss_baseline,
            [this](const v1::CdgnssBaseline& m, const bus::SampleMeta& meta) { receive(baselines, m, meta); },
            [this](const bus::PeerEvent& e) { peer(baselines, e); }),
        nav_sub(
            bus, bus::topic::nav_state,
            [this](const v1::NavState& m, const bus::SampleMeta& meta) { receive(navs, m, meta); },
            [this](const bus::PeerEvent& e) { peer(navs, e); }),
        started_ns(bus.now_gps_ns()) {}

  // On the bus's listener thread: refuse what is not ours, queue the rest for step().
  template <class Msg>
  void receive(Inbox<Msg>& inbox, const Msg& m, const bus::SampleMeta& meta) {
    std::lock_guard lock(mutex);
    if (meta.vehicle != bus.vehicle()) {
      ++pending_rejections[reason::wrong_vehicle];
    } else if (!inbox.guard.accept(meta.seq)) {
      ++pending_rejections[reason::sequence_regression];
    } else if (inbox.queue.size() >= config.inbox_depth) {
      ++pending_rejections[reason::inbox_overflow];
    } else {
      inbox.queue.push_back(m);
    }
  }
  template <class Msg>
  void peer(Inbox<Msg>& inbox, const bus::PeerEvent& e) {
    std::lock_guard lock(mutex);
    if (e.change == bus::PeerChange::left && e.vehicle == bus.vehicle()) inbox.guard.reset();
  }

  static BaselineInput decode(const v1::CdgnssBaseline& b) {
    BaselineInput in;
    in.deputy = b.deputy();
    in.t_gps_ns = b.header().t_gps_ns();
    in.r_sd_ned_m = {b.r_sd_ned_m().x(), b.r_sd_ned_m().y(), b.r_sd_ned_m().z()};
    in.cov_upper_m2.assign(b.r_sd_cov_ned_m2().upper().begin(), b.r_sd_cov_ned_m2().upper().end());
    return in;
  }
  static NavStateInput decode(const v1::NavState& n) {
    NavStateInput in;
    in.t_gps_ns = n.header().t_gps_ns();
    in.q_nb_wxyz = {n.q_nb().w(), n.q_nb().x(), n.q_nb().y(), n.q_nb().z()};
    in.labels.assign(n.error_state_labels().begin(), n.error_state_labels().end());
    in.cov_rows = n.error_covariance().rows();
    in.cov_cols = n.error_covariance().cols();
    in.cov_values.assign(n.error_covariance().values().begin(), n.error_covariance().values().end());
    return in;
  }

  bool publish(const LosOutput& o, const std::string& source, bool camera_fields) {
    v1::VisionLos& m = los_msg;
    m.Clear();
    m.mutable_header()->set_t_gps_ns(o.t_gps_ns);
    m.mutable_header()->set_source(source);
    m.set_deputy(o.deputy);
    m.set_camera(o.camera);
    if (camera_fields) {
      m.set_pixel_u_px(o.pixel_px.x());
      m.set_pixel_v_px(o.pixel_px.y());
      for (const double v : {o.cov_px2(0, 0), o.cov_px2(0, 1), o.cov_px2(1, 1)})
        m.mutable_pixel_cov_px2()->add_upper(v);
      m.set_blob_size_px(o.blob_size_px);
    }
    m.mutable_u_los_c()->set_x(o.u_los_crf.x());
    m.mutable_u_los_c()->set_y(o.u_los_crf.y());
    m.mutable_u_los_c()->set_z(o.u_los_crf.z());
    m.set_azimuth_rad(o.az_rad);
    m.set_elevation_rad(o.el_rad);
    for (const double v : {o.cov_azel_rad2(0, 0), o.cov_azel_rad2(0, 1), o.cov_azel_rad2(1, 1)})
      m.mutable_azel_cov_rad2()->add_upper(v);
    m.set_score(o.score);
    m.set_track_state(to_proto(o.state));
    m.set_frame_index(o.frame_index);
    if (los_pub.publish(m, o.deputy) != bus::PublishResult::ok) return false;
    ++published[o.deputy];
    return true;
  }

  const bus::Bus& bus;
  Core& core;
  NodeConfig config;
  bus::Publisher<v1::VisionLos> los_pub;
  bus::Publisher<v1::VehicleStatus> status_pub;
  std::mutex mutex;  // the inboxes and pending_rejections (filled on the listener thread)
  Inbox<v1::CdgnssBaseline> baselines;
  Inbox<v1::NavState> navs;
  std::map<std::string, std::uint64_t> pending_rejections;
  bus::Subscription<v1::CdgnssBaseline> baseline_sub;
  bus::Subscription<v1::NavState> nav_sub;
  std::int64_t started_ns = 0;
  std::int64_t next_status_ns = INT64_MIN;
  std::map<std::string, std::uint64_t> published;
  v1::VisionLos los_msg;
  v1::VehicleStatus status_msg;
};

Node::Node(const bus::Bus& bus, Core& core, NodeConfig config)
    : core_(core), impl_(std::make_unique<Impl>(bus, core, std::move(config))) {}

Node::~Node() = default;

void Node::step() {
  std::deque<v1::CdgnssBaseline> baselines;
  std::deque<v1::NavState> navs;
  std::map<std::string, std::uint64_t> rejected;
  {
    std::lock_guard lock(impl_->mutex);
    baselines.swap(impl_->baselines.queue);
    navs.swap(impl_->navs.queue);
    rejected.swap(impl_->pending_rejections);
  }
  for (const auto& [why, n] : rejected)
    for (std::uint64_t k = 0; k < n; ++k) core_.count(why.c_str());
  // Attitudes first: a baseline's frame may be searched right after this step.
  for (const v1::NavState& n : navs) core_.on_nav_state(Impl::decode(n));
  for (const v1::CdgnssBaseline& b : baselines) core_.on_baseline(Impl::decode(b));
  core_.tick();
  const std::int64_t now = impl_->bus.now_gps_ns();
  // A clock jump backwards restarts the status period.
  if (now >= impl_->next_status_ns || impl_->next_status_ns - now > impl_->config.status_period_ns) {
    publish_status();
    impl_->next_status_ns = now + impl_->config.status_period_ns;
  }
}

FrameOutcome Node::process(const FrameInput& frame) {
  step();
  FrameOutcome out = core_.process(frame);
  for (const LosOutput& los : out.los) impl_->publish(los, "camera", true);
  return out;
}

bool Node::publish(const LosOutput& los, const std::string& source) {
  return impl_->publish(los, source, false);
}

void Node::publish_status(bool stopping) {
  v1::VehicleStatus& s = impl_->status_msg;
  s.Clear();
  const std::int64_t now = impl_->bus.now_gps_ns();
  s.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now));
  s.mutable_header()->set_source(impl_->config.service);
  s.set_service(impl_->config.service);
  s.set_role(v1::VEHICLE_ROLE_CHIEF);
  const Phase phase = core_.phase();
  s.set_state(stopping ? v1::SERVICE_STATE_STOPPING
              : phase == Phase::waiting_for_attitude || phase == Phase::waiting_for_baseline
                  ? v1::SERVICE_STATE_STARTING
                  : v1::SERVICE_STATE_RUNNING);
  s.set_software_version(impl_->config.software_version);
  s.set_dds_vendor(std::string(bus::to_string(impl_->bus.vendor())));
  s.set_uptime_ns(now - impl_->started_ns);
  s.set_heartbeat_period_ns(impl_->config.status_period_ns);
  bus::fill_status_counters(impl_->bus.counters(), s);
  s.set_phase(to_string(phase));
  s.set_phase_since_gps_ns(core_.phase_since_gps_ns());
  for (const auto& [why, n] : core_.rejections()) {
    v1::ReasonCount* r = s.add_rejections();
    r->set_reason(why);
    r->set_count(n);
  }
  const CoreStats& st = core_.stats();
  s.add_messages("frames searched " + std::to_string(st.frames_searched) + ", detected " +
                 std::to_string(st.detected) + ", bad " + std::to_string(st.bad_frames));
  impl_->status_pub.publish(s, impl_->config.service);
}

const std::map<std::string, std::uint64_t>& Node::published() const { return impl_->published; }

}  // namespace coopnav::vision_service
