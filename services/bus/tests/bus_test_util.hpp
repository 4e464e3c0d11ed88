// Helpers shared by the bus's integration and multi-process tests.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace coopnav::bus::testing {

// Polls `done` every 2 ms until it holds or the time-out passes.
inline bool eventually(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace coopnav::bus::testing
