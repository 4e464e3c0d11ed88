// Private: SPP on RTKLIB records, shared by the per-epoch and file entry points.
#pragma once

#include <optional>

#include "coopnav/gnss/spp.hpp"
#include "rtklib_abi.hpp"

namespace coopnav::gnss::rtk {

prcopt_t spp_options(const SppOptions& options);
std::optional<SppFix> spp_from_obsd(const obsd_t* obs, int n, const nav_t& nav, const prcopt_t& opt);

}  // namespace coopnav::gnss::rtk
