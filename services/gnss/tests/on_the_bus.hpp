// What the gnss service tests share: buses of the in-process backend on a step clock.
#pragma once

#include <string>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/step_clock.hpp"

namespace coopnav::gnss_service::testing {

// A participant of vehicle `vehicle` on `domain`, its time the step clock's.
inline bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock, int domain) {
  return bus::inproc::options(vehicle, clock, domain);
}

}  // namespace coopnav::gnss_service::testing
