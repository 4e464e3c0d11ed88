// The bus counters as they travel in vehicle/status.
#pragma once

#include <vector>

#include "coopnav/bus/counters.hpp"
#include "coopnav/v1/vehicle_status.pb.h"

namespace coopnav::bus {

// Replaces status.bus_counters with one entry per topic of `counters` (Bus::counters()).
void fill_status_counters(const std::vector<TopicCounters>& counters, v1::VehicleStatus& status);

}  // namespace coopnav::bus
