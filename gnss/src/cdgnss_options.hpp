// Private: the RTKLIB processing options a CdgnssOptions stands for.
#pragma once

#include "coopnav/gnss/cdgnss.hpp"
#include "rtklib_abi.hpp"

namespace coopnav::gnss::rtk {

prcopt_t cdgnss_prcopt(const CdgnssOptions& options);

}  // namespace coopnav::gnss::rtk
