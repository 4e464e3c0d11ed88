// StepClock: GPS time that moves only when told to. Given to BusOptions::now_gps_ns (and to
// the services' cores), it makes a run independent of the wall clock: faster than real time,
// the same on a loaded machine, and able to jump (clock-jump tests).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

namespace coopnav::bus {

class StepClock {
 public:
  explicit StepClock(std::int64_t start_gps_ns)
      : now_(std::make_shared<std::atomic<std::int64_t>>(start_gps_ns)) {}

  std::int64_t now_gps_ns() const { return now_->load(std::memory_order_acquire); }
  void advance_by(std::int64_t dt_ns) { now_->fetch_add(dt_ns, std::memory_order_acq_rel); }
  // Sets the time, forwards or backwards: a clock jump.
  void set(std::int64_t t_gps_ns) { now_->store(t_gps_ns, std::memory_order_release); }

  // A function reading this clock that stays valid after the StepClock is gone.
  std::function<std::int64_t()> source() const {
    return [now = now_] { return now->load(std::memory_order_acquire); };
  }

 private:
  std::shared_ptr<std::atomic<std::int64_t>> now_;
};

}  // namespace coopnav::bus
