// The gnss service's refusals per reason id ("cdgnss.over_capacity", "gnss.time_backwards"):
// the services' one ReasonCounts.
#pragma once

#include "coopnav/services/reason_counts.hpp"

namespace coopnav::gnss_service {
using ReasonCounts = services::ReasonCounts;
}  // namespace coopnav::gnss_service
