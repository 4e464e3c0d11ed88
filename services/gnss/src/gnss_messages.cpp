#include "gnss_messages.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/bus/status_counters.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/services/geometry_fields.hpp"

namespace coopnav::gnss_service {
namespace {

using services::set_covariance;
using services::set_vector;

v1::FixStatus to_v1(gnss::FixStatus s) {
  switch (s) {
    case gnss::FixStatus::fixed:
      return v1::FIX_STATUS_FIXED;
    case gnss::FixStatus::float_ambiguities:
      return v1::FIX_STATUS_FLOAT;
    case gnss::FixStatus::single:
      return v1::FIX_STATUS_SINGLE;
    default:
      return v1::FIX_STATUS_NONE;
  }
}

}  // namespace

void to_message(const NamedBaseline& nb, v1::CdgnssBaseline& b) {
  const gnss::CdgnssBaseline& s = nb.baseline;
  b.Clear();
  b.mutable_header()->set_t_gps_ns(s.t_gps_ns);
  b.mutable_header()->set_source("cdgnss");
  b.set_deputy(nb.deputy);
  set_vector(b.mutable_r_sd_ned_m(), s.r_sd_ned_m);
  set_covariance(b.mutable_r_sd_cov_ned_m2(), s.cov_r_sd_ned_m2);
  set_vector(b.mutable_r_sd_ecef_m(), s.r_sd_ecef_m);
  const core::Geodetic chief = core::geodetic_from_ecef(s.r_chief_ecef_m);
  b.mutable_chief_position()->set_lat_rad(chief.lat_rad);
  b.mutable_chief_position()->set_lon_rad(chief.lon_rad);
  b.mutable_chief_position()->set_height_m(chief.height_m);
  b.set_status(to_v1(s.status));
  b.set_ar_ratio(s.ratio);
  b.set_satellites_used(static_cast<std::uint32_t>(s.satellites));
  b.set_age_of_differential_s(s.age_s);
  b.set_mode("moving-base");
}

void to_message(const gnss::SppFix& s, v1::GnssFix& fix) {
  fix.Clear();
  fix.mutable_header()->set_t_gps_ns(s.t_gps_ns);
  fix.set_status(v1::FIX_STATUS_SINGLE);
  fix.set_solver("rtklib-pntpos");
  fix.mutable_position()->set_lat_rad(s.lat_rad);
  fix.mutable_position()->set_lon_rad(s.lon_rad);
  fix.mutable_position()->set_height_m(s.height_m);
  set_vector(fix.mutable_r_ecef_m(), s.r_ecef_m);
  const Eigen::Matrix3d C = core::C_ne(s.lat_rad, s.lon_rad);
  set_covariance(fix.mutable_position_cov_ned_m2(), C * s.cov_ecef_m2 * C.transpose());
  set_vector(fix.mutable_v_ned_mps(), C * s.v_ecef_mps);
  auto* clock = fix.add_clocks();
  clock->set_constellation(v1::CONSTELLATION_GPS);
  clock->set_bias_m(s.receiver_clock_bias_m);
  fix.set_satellites_used(static_cast<std::uint32_t>(s.satellites_used));
}

void add_bus_reasons(const std::vector<bus::TopicCounters>& counters, ReasonCounts& out) {
  for (const auto& c : counters) {
    for (const bus::DropReason r : bus::kDropReasons) out.add(bus::reason_id(r), c.of(r));
  }
}

void fill_status(const bus::Bus& bus, const StatusFields& f, v1::ServiceState state, std::int64_t now_gps_ns,
                 const ReasonCounts& rejections, v1::VehicleStatus& out) {
  out.mutable_header()->set_t_gps_ns(std::max<std::int64_t>(1, now_gps_ns));
  out.mutable_header()->set_source(std::string(f.service));
  out.set_service(std::string(f.service));
  out.set_role(f.role);
  out.set_state(state);
  out.set_software_version(std::string(f.software_version));
  out.set_dds_vendor(std::string(bus::to_string(bus.vendor())));
  out.set_uptime_ns(now_gps_ns - f.started_gps_ns);
  bus::fill_status_counters(bus.counters(), out);
  out.set_phase(std::string(f.phase));
  out.set_phase_since_gps_ns(f.phase_since_gps_ns);
  for (const auto& [id, n] : rejections.all()) {
    auto* r = out.add_rejections();
    r->set_reason(id);
    r->set_count(n);
  }
}

}  // namespace coopnav::gnss_service
