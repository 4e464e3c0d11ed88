// The message a Publisher is writing on this thread. Private to the bus templates.
#pragma once

#include <cstddef>
#include <cstdint>

#include "coopnav/bus/topics.hpp"

namespace coopnav::bus::detail {

struct BusState;

// The message a Publisher is writing on this thread, while its write() runs. The
// vendors may hand the sample to readers of the writing participant inside the
// write, on this thread (Fast DDS does, before it sends to the network), so a
// Subscription of the same Bus whose sample carries exactly these bytes uses the
// message itself instead of decoding them again.
struct LocalWrite {
  const BusState* bus = nullptr;
  const TopicSpec* spec = nullptr;
  const void* message = nullptr;  // a Msg of spec's message type
  const std::uint8_t* bytes = nullptr;
  std::size_t size = 0;
};
const LocalWrite*& current_local_write();  // thread-local

class LocalWriteScope {
 public:
  explicit LocalWriteScope(const LocalWrite& w) : previous_(current_local_write()) {
    current_local_write() = &w;
  }
  ~LocalWriteScope() { current_local_write() = previous_; }
  LocalWriteScope(const LocalWriteScope&) = delete;
  LocalWriteScope& operator=(const LocalWriteScope&) = delete;

 private:
  const LocalWrite* previous_;
};

}  // namespace coopnav::bus::detail
