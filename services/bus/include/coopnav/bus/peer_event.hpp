// A remote vehicle appearing on or vanishing from one topic.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace coopnav::bus {

enum class PeerChange { joined, left };

enum class LeftReason {
  none,             // (joined events)
  writer_gone,      // the writer was deleted: clean shutdown, reported at once
  liveliness_lost,  // no write or liveliness assertion within the lease (killed, hung, cut off)
  data_timeout,     // writer alive but no sample within the topic's deadline
};

std::string_view to_string(PeerChange c);
std::string_view to_string(LeftReason r);

struct PeerEvent {
  PeerChange change = PeerChange::joined;
  LeftReason reason = LeftReason::none;
  std::string vehicle;
  std::string topic;
  std::int64_t t_gps_ns = 0;  // the bus clock when the event was noticed
};

}  // namespace coopnav::bus
