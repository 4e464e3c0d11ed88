// The gnss service's messages at the bus edge (private to the library).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "coopnav/bus/counters.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/services/gnss/cdgnss_core.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"

namespace coopnav::gnss_service {

Eigen::Vector3d ecef_to_geodetic(const Eigen::Vector3d& r_ecef_m);  // lat_rad, lon_rad, height_m (WGS84)
void to_message(const NamedBaseline& b, v1::CdgnssBaseline& out);
void to_message(const gnss::SppFix& s, v1::GnssFix& out);
// What the bus dropped on this process's topics, as bus.<reason>.
void add_bus_reasons(const std::vector<bus::TopicCounters>& counters, ReasonCounts& out);

}  // namespace coopnav::gnss_service
