#include "coopnav/services/record/standard.hpp"

#include <cmath>

#include "coopnav/bus/topics.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "foxglove/FrameTransform.pb.h"
#include "foxglove/LocationFix.pb.h"

namespace coopnav::record {
namespace {

void set_time(google::protobuf::Timestamp& t, std::int64_t ns) {
  t.set_seconds(ns / 1'000'000'000);
  t.set_nanos(static_cast<std::int32_t>(ns % 1'000'000'000));
}

// The NED covariance (upper triangle xx xy xz yy yz zz) as ENU, row-major 3x3.
bool enu_covariance(const v1::Covariance3& c, foxglove::LocationFix& f) {
  if (c.upper_size() != 6) return false;
  const auto& u = c.upper();
  const double ned[3][3] = {{u[0], u[1], u[2]}, {u[1], u[3], u[4]}, {u[2], u[4], u[5]}};
  // ENU axis i is NED axis from[i], with sign[i].
  constexpr int from[3] = {1, 0, 2};
  constexpr double sign[3] = {1.0, 1.0, -1.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.add_position_covariance(sign[i] * sign[j] * ned[from[i]][from[j]]);
  return true;
}

}  // namespace

std::vector<StandardMessage> standard_messages(std::string_view topic, std::string_view payload) {
  std::vector<StandardMessage> out;
  if (topic == bus::topic::gnss_fix) {
    v1::GnssFix m;
    if (!m.ParseFromArray(payload.data(), static_cast<int>(payload.size())) || !m.has_position()) return out;
    if (m.status() == v1::FIX_STATUS_NONE) return out;  // no position to show
    foxglove::LocationFix f;
    set_time(*f.mutable_timestamp(), m.header().t_gps_ns());
    f.set_frame_id(m.header().vehicle());
    f.set_latitude(core::rad_to_deg(m.position().lat_rad()));
    f.set_longitude(core::rad_to_deg(m.position().lon_rad()));
    f.set_altitude(m.position().height_m());
    f.set_position_covariance_type(enu_covariance(m.position_cov_ned_m2(), f)
                                       ? foxglove::LocationFix::KNOWN
                                       : foxglove::LocationFix::UNKNOWN);
    if (m.has_v_ned_mps()) {
      const v1::Vector3& v = m.v_ned_mps();
      f.mutable_velocity()->set_x(v.y());
      f.mutable_velocity()->set_y(v.x());
      f.mutable_velocity()->set_z(-v.z());
    }
    out.push_back({std::string(kLocationTopicPrefix) + m.header().vehicle(), "foxglove.LocationFix",
                   f.SerializeAsString()});
  } else if (topic == bus::topic::cdgnss_baseline) {
    v1::CdgnssBaseline m;
    if (!m.ParseFromArray(payload.data(), static_cast<int>(payload.size())) || m.deputy().empty()) return out;
    const v1::Vector3& r = m.r_sd_ned_m();
    if (!std::isfinite(r.x()) || !std::isfinite(r.y()) || !std::isfinite(r.z())) return out;
    foxglove::FrameTransform t;
    set_time(*t.mutable_timestamp(), m.header().t_gps_ns());
    t.set_parent_frame_id(m.header().vehicle());
    t.set_child_frame_id(m.deputy());
    t.mutable_translation()->set_x(r.y());   // east
    t.mutable_translation()->set_y(r.x());   // north
    t.mutable_translation()->set_z(-r.z());  // up
    t.mutable_rotation()->set_w(1.0);
    out.push_back({std::string(kTransformTopic), "foxglove.FrameTransform", t.SerializeAsString()});
  }
  return out;
}

}  // namespace coopnav::record
