// What a Bus shares with its publishers and subscriptions. Private to the bus.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "backend.hpp"
#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/counters.hpp"

namespace coopnav::bus::detail {

inline constexpr std::size_t kTopicCount = 10;

struct AtomicCounters {
  std::atomic<std::uint64_t> published{0}, publish_failed{0}, accepted{0}, unparsable{0}, wrong_type{0},
      unsupported_schema{0}, inconsistent_envelope{0}, from_future{0}, too_old{0}, oversized{0},
      queue_overflow{0}, peers_joined{0}, peers_left{0};

  std::atomic<std::uint64_t>& of(DropReason r);
  TopicCounters snapshot(std::string_view topic) const;
};

// Logs at most one line per second per key; counts what it held back.
class RateLimitedLog {
 public:
  void log(std::string_view topic, std::string_view what, std::string_view detail);

 private:
  std::mutex mutex_;
  struct Entry {
    std::chrono::steady_clock::time_point last{};
    std::uint64_t suppressed = 0;
  };
  std::map<std::string, Entry, std::less<>> entries_;
};

struct BusState {
  BusOptions options;
  std::shared_ptr<Participant> participant;
  std::array<AtomicCounters, kTopicCount> counters;
  RateLimitedLog log;

  // Idle writers assert their MANUAL_BY_TOPIC liveliness from this thread.
  std::mutex writers_mutex;
  std::set<EnvelopeWriter*> writers;
  std::condition_variable stop_cv;
  bool stopping = false;
  std::thread asserter;

  explicit BusState(BusOptions o);
  ~BusState();
  std::int64_t now_gps_ns() const { return options.now_gps_ns(); }
  void add_writer(EnvelopeWriter* w);
  void remove_writer(EnvelopeWriter* w);
};

}  // namespace coopnav::bus::detail
