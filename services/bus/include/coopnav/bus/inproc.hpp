// The in-process backend (Vendor::inproc): buses of one process on one domain id exchange
// samples synchronously, without DDS, with the QoS semantics of the DDS backends (keyed
// last value of latched topics for late joiners, reliable delivery, deadlines, writer
// gone and liveliness lost). With a StepClock it runs a whole swarm in one process,
// deterministically. These calls are what a test needs beyond the Bus API.
#pragma once

#include <string>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/step_clock.hpp"

namespace coopnav::bus::inproc {

// A SIGKILL of the process owning `bus`: every reader that heard one of its writers is
// told liveliness_lost at once, and nothing it writes from now on is delivered (its
// goodbyes included). Throws BusError when `bus` is not on the in-process backend.
void kill(const Bus& bus);

// Reports every instance of `domain` silent for longer than its topic's deadline, on
// each reader's bus clock. Writes check too; a stepped run calls this after each step so
// that a swarm gone silent is noticed. No effect on a domain without in-process buses.
void check_deadlines(int domain);

// A participant of vehicle `vehicle` on the in-process `domain`, its time the step clock's.
inline BusOptions options(const std::string& vehicle, const StepClock& clock, int domain) {
  BusOptions o;
  o.vendor = Vendor::inproc;
  o.domain = domain;
  o.vehicle = vehicle;
  o.now_gps_ns = clock.source();
  return o;
}

}  // namespace coopnav::bus::inproc
