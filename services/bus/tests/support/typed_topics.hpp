// Compile-time dispatch from a topic name to its message type (tests, probe, benchmarks).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"

namespace coopnav::bus::testing {

// Calls f.template operator()<Msg>() with the message type of `topic`.
template <class F>
decltype(auto) visit_topic(std::string_view name, F&& f) {
  if (name == topic::imu) return f.template operator()<v1::ImuSample>();
  if (name == topic::mag) return f.template operator()<v1::MagSample>();
  if (name == topic::gnss_raw) return f.template operator()<v1::GnssRawEpoch>();
  if (name == topic::gnss_ephemeris) return f.template operator()<v1::GnssEphemeris>();
  if (name == topic::gnss_fix) return f.template operator()<v1::GnssFix>();
  if (name == topic::cdgnss_baseline) return f.template operator()<v1::CdgnssBaseline>();
  if (name == topic::vision_los) return f.template operator()<v1::VisionLos>();
  if (name == topic::nav_state) return f.template operator()<v1::NavState>();
  if (name == topic::vehicle_status) return f.template operator()<v1::VehicleStatus>();
  if (name == topic::sim_truth) return f.template operator()<v1::SimTruth>();
  throw std::invalid_argument("unknown topic " + std::string(name));
}

}  // namespace coopnav::bus::testing
