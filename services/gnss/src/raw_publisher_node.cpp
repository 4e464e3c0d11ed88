#include "coopnav/services/gnss/raw_publisher_node.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "gnss_messages.hpp"

namespace coopnav::gnss_service {

struct RawPublisherNode::Impl {
  bus::Bus& bus;
  RawPublisherCore& core;
  RawPublisherNodeOptions options;
  bus::Publisher<v1::GnssRawEpoch> raw_pub;
  bus::Publisher<v1::GnssFix> fix_pub;
  bus::Publisher<v1::GnssEphemeris> eph_pub;
  bus::Publisher<v1::VehicleStatus> status_pub;
  RawPublisherOutput published;
  std::uint64_t raws = 0, fixes = 0;
  std::array<std::uint64_t, 3> ephemerides{};  // per EphemerisOut::Kind
  std::int64_t started_ns = 0, next_status_ns = 0;
  RawPublisherPhase status_phase = RawPublisherPhase::waiting_for_receiver;
  bool status_sent = false;
  v1::GnssRawEpoch raw_msg;
  v1::GnssFix fix_msg;
  v1::GnssEphemeris eph_msg;

  Impl(bus::Bus& b, RawPublisherCore& c, RawPublisherNodeOptions o)
      : bus(b),
        core(c),
        options(std::move(o)),
        raw_pub(b, bus::topic::gnss_raw),
        fix_pub(b, bus::topic::gnss_fix),
        eph_pub(b, bus::topic::gnss_ephemeris),
        status_pub(b, bus::topic::vehicle_status) {}

  bool publish(const EphemerisOut& e, std::int64_t now_ns) {
    eph_msg.Clear();
    eph_msg.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_ns));
    eph_msg.mutable_header()->set_source(e.source.empty() ? options.source : e.source);
    std::visit([this](const auto& d) { services::to_message(d, eph_msg); }, e.data);
    return eph_pub.publish(eph_msg, e.key) == bus::PublishResult::ok;
  }

  bool publish(const gnss::ObservationEpoch& e) {
    raw_msg.Clear();
    services::to_message(e, raw_msg);
    raw_msg.mutable_header()->set_source(options.source);
    raw_msg.set_receiver_model(options.receiver_model);
    if (options.pseudorange_sigma_m > 0.0)
      for (auto& s : *raw_msg.mutable_satellites())
        for (auto& sig : *s.mutable_signals()) sig.set_pseudorange_sigma_m(options.pseudorange_sigma_m);
    return raw_pub.publish(raw_msg) == bus::PublishResult::ok;
  }

  bool publish(const gnss::SppFix& f) {
    to_message(f, fix_msg);
    fix_msg.mutable_header()->set_source(options.source);
    fix_msg.set_solver(options.fix_solver);
    return fix_pub.publish(fix_msg) == bus::PublishResult::ok;
  }

  ReasonCounts all_rejections() const {
    ReasonCounts all = core.rejections();
    add_bus_reasons(bus.counters(), all);
    return all;
  }
};

RawPublisherNode::RawPublisherNode(bus::Bus& bus, RawPublisherCore& core, RawPublisherNodeOptions options)
    : impl_(std::make_unique<Impl>(bus, core, std::move(options))) {}
RawPublisherNode::~RawPublisherNode() = default;

const RawPublisherOutput& RawPublisherNode::poll(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  if (s.started_ns == 0) s.started_ns = now_gps_ns;
  RawPublisherOutput out = s.core.step(now_gps_ns);
  s.published = {};
  for (EphemerisOut& e : out.ephemerides) {
    if (!s.publish(e, now_gps_ns)) continue;
    ++s.ephemerides[static_cast<std::size_t>(e.kind)];
    s.published.ephemerides.push_back(std::move(e));
  }
  for (gnss::ObservationEpoch& e : out.raw) {
    if (!s.publish(e)) continue;
    ++s.raws;
    s.published.raw.push_back(std::move(e));
  }
  for (const gnss::SppFix& f : out.fixes) {
    if (!s.publish(f)) continue;
    ++s.fixes;
    s.published.fixes.push_back(f);
  }
  s.published.own = std::move(out.own);
  const bool due = s.options.status_interval_s > 0.0 && now_gps_ns >= s.next_status_ns;
  if (!s.status_sent || s.core.phase() != s.status_phase || due) publish_status(now_gps_ns);
  return s.published;
}

void RawPublisherNode::publish_status(std::int64_t now_gps_ns, bool stopping) {
  Impl& s = *impl_;
  const RawPublisherPhase p = s.core.phase();
  const v1::ServiceState state = stopping                                  ? v1::SERVICE_STATE_STOPPING
                                 : p == RawPublisherPhase::publishing      ? v1::SERVICE_STATE_RUNNING
                                 : p == RawPublisherPhase::receiver_silent ? v1::SERVICE_STATE_DEGRADED
                                                                           : v1::SERVICE_STATE_STARTING;
  const v1::VehicleRole role = s.options.chief ? v1::VEHICLE_ROLE_CHIEF : v1::VEHICLE_ROLE_DEPUTY;
  v1::VehicleStatus status;
  fill_status(
      s.bus,
      {"gnss", role, s.options.software_version, s.started_ns, to_string(p), s.core.phase_since_gps_ns()},
      state, now_gps_ns, s.all_rejections(), status);
  if (s.options.status_messages)
    for (const std::string& line : s.options.status_messages()) status.add_messages(line);
  status.add_messages(status_line());
  status.set_heartbeat_period_ns(static_cast<std::int64_t>(s.options.status_interval_s * 1e9));
  s.status_pub.publish(status, "gnss");
  s.status_phase = p;
  s.status_sent = true;
  if (s.options.status_interval_s > 0.0)
    s.next_status_ns = now_gps_ns + static_cast<std::int64_t>(s.options.status_interval_s * 1e9);
}

std::uint64_t RawPublisherNode::raw_published() const { return impl_->raws; }
std::uint64_t RawPublisherNode::fixes_published() const { return impl_->fixes; }
std::uint64_t RawPublisherNode::ephemerides_published(EphemerisOut::Kind kind) const {
  return impl_->ephemerides[static_cast<std::size_t>(kind)];
}
ReasonCounts RawPublisherNode::all_rejections() const { return impl_->all_rejections(); }

std::string RawPublisherNode::status_line() const {
  char text[256];
  std::snprintf(text, sizeof text,
                "published: %llu raw epochs, %llu fixes (%llu epochs without SPP), %llu ephemerides",
                static_cast<unsigned long long>(impl_->raws), static_cast<unsigned long long>(impl_->fixes),
                static_cast<unsigned long long>(impl_->core.spp_failed()),
                static_cast<unsigned long long>(ephemerides_published(EphemerisOut::Kind::decoded)));
  return text;
}

}  // namespace coopnav::gnss_service
