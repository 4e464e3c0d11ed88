#include "coopnav/bus/status_counters.hpp"

namespace coopnav::bus {

void fill_status_counters(const std::vector<TopicCounters>& counters, v1::VehicleStatus& status) {
  status.clear_bus_counters();
  for (const TopicCounters& c : counters) {
    v1::BusTopicCounters* out = status.add_bus_counters();
    out->set_topic(c.topic);
    out->set_published(c.published);
    out->set_publish_failed(c.publish_failed);
    out->set_accepted(c.accepted);
    out->set_unparsable(c.unparsable);
    out->set_wrong_type(c.wrong_type);
    out->set_unsupported_schema(c.unsupported_schema);
    out->set_inconsistent_envelope(c.inconsistent_envelope);
    out->set_from_future(c.from_future);
    out->set_too_old(c.too_old);
    out->set_oversized(c.oversized);
    out->set_queue_overflow(c.queue_overflow);
    out->set_peers_joined(c.peers_joined);
    out->set_peers_left(c.peers_left);
  }
}

}  // namespace coopnav::bus
