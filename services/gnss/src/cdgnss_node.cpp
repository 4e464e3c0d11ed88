#include "coopnav/services/gnss/cdgnss_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "gnss_messages.hpp"

namespace coopnav::gnss_service {

struct CdgnssNode::Impl {
  bus::Bus& bus;
  CdgnssCore& core;
  CdgnssNodeOptions options;
  // Deep enough for a burst of every deputy's epochs between two polls; a flood overflows it
  // (bus.queue_overflow) instead of growing without bound.
  bus::Subscription<v1::GnssRawEpoch> raw;
  std::unique_ptr<bus::Subscription<v1::GnssEphemeris>> ephemeris;
  bus::Publisher<v1::CdgnssBaseline> baseline_pub;
  std::unique_ptr<bus::Publisher<v1::VehicleStatus>> status_pub;
  std::deque<std::pair<std::int64_t, std::size_t>> own;  // the chief's recent gnss/raw: stamp, satellites
  std::vector<NamedBaseline> published_now;
  std::uint64_t published = 0, bad_ephemerides = 0;
  std::int64_t next_status_ns = 0, started_ns = 0;
  CdgnssPhase status_phase = CdgnssPhase::waiting_for_chief;
  bool status_sent = false;

  Impl(bus::Bus& b, CdgnssCore& c, CdgnssNodeOptions o)
      : bus(b),
        core(c),
        options(std::move(o)),
        raw(b, bus::topic::gnss_raw, {}, {}, 1024),
        baseline_pub(b, bus::topic::cdgnss_baseline) {
    if (options.take_ephemerides)
      ephemeris = std::make_unique<bus::Subscription<v1::GnssEphemeris>>(b, bus::topic::gnss_ephemeris);
    if (options.publish_status)
      status_pub = std::make_unique<bus::Publisher<v1::VehicleStatus>>(b, bus::topic::vehicle_status);
  }

  bool is_own(const v1::GnssRawEpoch& m) const {
    const std::pair<std::int64_t, std::size_t> key{m.header().t_gps_ns(),
                                                   static_cast<std::size_t>(m.satellites_size())};
    return std::find(own.begin(), own.end(), key) != own.end();
  }

  void drain() {
    const std::string& chief = core.config().chief;
    while (auto r = raw.take()) {
      if (r->vehicle == chief && is_own(r->message)) continue;  // our own echo
      services::RawRejects rejects;
      std::string why;
      const auto epoch = services::from_message(r->message, rejects, &why);
      core.refuse("cdgnss.unusable_satellite", rejects.satellites);
      core.refuse("cdgnss.unusable_signal", rejects.signals);
      if (!epoch) {
        core.refuse("cdgnss.bad_epoch");
        continue;
      }
      core.add_epoch(r->vehicle, *epoch);
    }
    if (!ephemeris) return;
    while (auto m = ephemeris->take()) {
      if (m->vehicle == chief) continue;  // the chief's own navigation data is already in nav
      std::string why;
      if (m->message.has_iono_utc()) {
        if (const auto p = services::ionosphere_utc_from_message(m->message, &why))
          core.add_ionosphere_utc(*p);
        else
          core.refuse("cdgnss.bad_ephemeris");
      } else if (const auto e = services::from_message(m->message, &why)) {
        core.add_ephemeris(*e);
      } else {
        core.refuse("cdgnss.bad_ephemeris");
      }
    }
  }

  ReasonCounts all_rejections() const {
    ReasonCounts all = core.rejections();
    add_bus_reasons(bus.counters(), all);
    return all;
  }
};

CdgnssNode::CdgnssNode(bus::Bus& bus, CdgnssCore& core, CdgnssNodeOptions options)
    : impl_(std::make_unique<Impl>(bus, core, std::move(options))) {}
CdgnssNode::~CdgnssNode() = default;

void CdgnssNode::own_epoch(const gnss::ObservationEpoch& e) { impl_->core.add_chief_epoch(e); }

void CdgnssNode::own_published(std::int64_t t_gps_ns, std::size_t satellites) {
  impl_->own.emplace_back(t_gps_ns, satellites);
  while (impl_->own.size() > 256) impl_->own.pop_front();
}

const std::vector<NamedBaseline>& CdgnssNode::poll(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  if (s.started_ns == 0) s.started_ns = now_gps_ns;
  s.published_now.clear();
  s.drain();
  v1::CdgnssBaseline m;
  for (NamedBaseline& b : s.core.step(now_gps_ns)) {
    to_message(b, m);
    if (s.baseline_pub.publish(m, b.deputy) != bus::PublishResult::ok) continue;
    ++s.published;
    s.published_now.push_back(std::move(b));
  }
  if (s.status_pub &&
      (!s.status_sent || s.core.phase() != s.status_phase || now_gps_ns >= s.next_status_ns)) {
    publish_status(now_gps_ns);
    s.next_status_ns = now_gps_ns + static_cast<std::int64_t>(s.options.status_interval_s * 1e9);
  }
  return s.published_now;
}

void CdgnssNode::publish_status(std::int64_t now_gps_ns, bool stopping) {
  Impl& s = *impl_;
  if (!s.status_pub) return;
  const CdgnssPhase p = s.core.phase();
  const v1::ServiceState state = stopping                              ? v1::SERVICE_STATE_STOPPING
                                 : p == CdgnssPhase::solving           ? v1::SERVICE_STATE_RUNNING
                                 : p == CdgnssPhase::waiting_for_chief ? v1::SERVICE_STATE_DEGRADED
                                                                       : v1::SERVICE_STATE_STARTING;
  v1::VehicleStatus status;
  fill_status(s.bus,
              {"cdgnss", v1::VEHICLE_ROLE_CHIEF, s.options.software_version, s.started_ns, to_string(p),
               s.core.phase_since_gps_ns()},
              state, now_gps_ns, s.all_rejections(), status);
  status.add_messages(status_line());
  status.set_heartbeat_period_ns(static_cast<std::int64_t>(s.options.status_interval_s * 1e9));
  s.status_pub->publish(status, "cdgnss");
  s.status_phase = p;
  s.status_sent = true;
}

std::uint64_t CdgnssNode::published() const { return impl_->published; }
ReasonCounts CdgnssNode::all_rejections() const { return impl_->all_rejections(); }

std::string CdgnssNode::status_line() const {
  const CdgnssCore& c = impl_->core;
  const ReasonCounts r = impl_->all_rejections();
  char text[256];
  std::snprintf(
      text, sizeof text,
      "cdgnss: %zu deputies, %llu baselines, engines created %llu dropped %llu, rejected %llu epochs %llu "
      "ephemerides",
      c.deputies().size(), static_cast<unsigned long long>(impl_->published),
      static_cast<unsigned long long>(c.engines_created()),
      static_cast<unsigned long long>(c.engines_dropped()),
      static_cast<unsigned long long>(r.of("cdgnss.bad_epoch")),
      static_cast<unsigned long long>(r.of("cdgnss.bad_ephemeris")));
  return text;
}

}  // namespace coopnav::gnss_service
