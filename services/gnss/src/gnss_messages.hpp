// The gnss service's messages at the bus edge (private to the library).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/counters.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/services/gnss/cdgnss_core.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"

namespace coopnav::gnss_service {

void to_message(const NamedBaseline& b, v1::CdgnssBaseline& out);
void to_message(const gnss::SppFix& s, v1::GnssFix& out);
// What the bus dropped on this process's topics, as bus.<reason>.
void add_bus_reasons(const std::vector<bus::TopicCounters>& counters, ReasonCounts& out);

// The vehicle/status of one part of the service (its service name and header.source: "gnss",
// "cdgnss"), with the bus's counters and vendor; uptime from started_gps_ns.
struct StatusFields {
  std::string_view service;
  v1::VehicleRole role = v1::VEHICLE_ROLE_DEPUTY;
  std::string_view software_version;
  std::int64_t started_gps_ns = 0;
  std::string_view phase;
  std::int64_t phase_since_gps_ns = 0;
};
void fill_status(const bus::Bus& bus, const StatusFields& f, v1::ServiceState state, std::int64_t now_gps_ns,
                 const ReasonCounts& rejections, v1::VehicleStatus& out);

}  // namespace coopnav::gnss_service
