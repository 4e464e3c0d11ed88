// Private: NavigationData owns an RTKLIB nav_t.
#pragma once

#include "coopnav/gnss/navigation_data.hpp"
#include "rtklib_abi.hpp"

namespace coopnav::gnss {

struct NavigationData::Impl {
  nav_t nav{};
  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() { freenav(&nav, 0xFF); }
};

}  // namespace coopnav::gnss
