// What the gnss service tests share: buses of the in-process backend on a step clock.
#pragma once

#include <string>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/step_clock.hpp"

namespace coopnav::gnss_service::testing {

// A participant of vehicle `vehicle` on `domain`, its time the step clock's.
inline bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock, int domain) {
  bus::BusOptions o;
  o.vendor = bus::Vendor::inproc;
  o.domain = domain;
  o.vehicle = vehicle;
  o.now_gps_ns = clock.source();
  return o;
}

}  // namespace coopnav::gnss_service::testing
