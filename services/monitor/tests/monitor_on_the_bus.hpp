// The monitor on the in-process bus and a step clock, for the service tests: a ground
// participant with the monitor's core and node, and services of vehicles, each its own participant.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "coopnav/bus/inproc.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/services/monitor/node.hpp"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"

namespace coopnav::monitor_service::on_the_bus {

inline constexpr std::int64_t kStart_ns = 1'300'000'000'000'000'000;
inline constexpr std::int64_t kStep_ns = 100'000'000;  // the swarm and the monitor step at 10 Hz
inline constexpr int kDomain = 7;

inline bus::BusOptions inproc(const std::string& vehicle, const bus::StepClock& clock) {
  return bus::inproc::options(vehicle, clock, kDomain);
}

inline v1::NavState nav_message(std::int64_t t_ns, std::vector<std::string> deputies = {}) {
  v1::NavState m;
  m.mutable_header()->set_t_gps_ns(t_ns);
  m.mutable_attitude()->set_heading_rad(0.5);
  auto* cov = m.mutable_error_covariance();
  for (int i = 0; i < 17; ++i) cov->add_values(1e-6);
  for (const auto& d : deputies) m.add_deputies_used(d);
  m.set_imu_samples(100);
  return m;
}

// One service of one vehicle: its own participant, its vehicle/status and (optionally) a data stream.
struct Service {
  Service(const bus::StepClock& clock, const std::string& vehicle, const std::string& name)
      : bus(inproc(vehicle, clock)), status(bus, bus::topic::vehicle_status), name(name) {}
  void publish_status(std::int64_t t_ns, const std::string& phase = "",
                      v1::ServiceState state = v1::SERVICE_STATE_RUNNING) {
    v1::VehicleStatus s;
    s.mutable_header()->set_t_gps_ns(t_ns);
    s.set_service(name);
    s.set_state(state);
    s.set_phase(phase);
    s.set_phase_since_gps_ns(kStart_ns);
    for (const auto& [reason, n] : rejections) {
      auto* r = s.add_rejections();
      r->set_reason(reason);
      r->set_count(n);
    }
    status.publish(s, name);
  }
  bus::Bus bus;
  bus::Publisher<v1::VehicleStatus> status;
  std::string name;
  std::vector<std::pair<std::string, std::uint64_t>> rejections;
};

class MonitorOnTheBus : public ::testing::Test {
 protected:
  void SetUp() override { start_monitor(false); }
  void start_monitor(bool truth) {
    node.reset();
    CoreConfig c;
    c.t0_gps_ns = kStart_ns;
    c.score_against_truth = truth;
    core = std::make_unique<MonitorCore>(c);
    node = std::make_unique<MonitorNode>(ground, *core, NodeOptions{truth});
  }
  // Steps the clock for `seconds`, calling `each(t_ns)` at every step, then polls the monitor.
  template <class F>
  void run(double seconds, F each) {
    const std::int64_t end_ns = clock.now_gps_ns() + static_cast<std::int64_t>(seconds * 1e9);
    while (clock.now_gps_ns() < end_ns) {
      clock.advance_by(kStep_ns);
      each(clock.now_gps_ns());
      bus::inproc::check_deadlines(kDomain);
      for (Report& r : node->poll(clock.now_gps_ns())) reports.push_back(std::move(r));
    }
  }
  void run(double seconds) {
    run(seconds, [](std::int64_t) {});
  }
  template <class T>
  std::vector<T> all_of() const {
    std::vector<T> out;
    for (const Report& r : reports)
      if (const T* t = std::get_if<T>(&r)) out.push_back(*t);
    return out;
  }
  std::vector<ServiceReport> changes_of(const std::string& vehicle, const std::string& service) const {
    std::vector<ServiceReport> out;
    for (const auto& s : all_of<ServiceReport>())
      if (s.vehicle == vehicle && s.service == service) out.push_back(s);
    return out;
  }
  const VehicleView& view(const std::string& vehicle) const { return core->vehicles().at(vehicle); }

  bus::StepClock clock{kStart_ns};
  bus::Bus ground{inproc("ground", clock)};
  std::unique_ptr<MonitorCore> core;
  std::unique_ptr<MonitorNode> node;
  std::vector<Report> reports;
};

}  // namespace coopnav::monitor_service::on_the_bus
