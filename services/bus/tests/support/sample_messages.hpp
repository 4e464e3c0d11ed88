// Fully populated, deterministic messages of every topic, for tests, the probe and benchmarks.
#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace coopnav::bus::testing {

// Sets every field of `m` (recursively; repeated fields get `repeat` elements, one
// member of each oneof) to values derived from `seed`. Header fields set by the
// Publisher are filled too and overwritten on publish.
void fill_all_fields(google::protobuf::Message& m, std::uint64_t seed, int repeat = 2);

// A new message of the topic's type, filled from `seed`, with header.t_gps_ns = stamp_ns.
std::unique_ptr<google::protobuf::Message> sample_for_topic(std::string_view topic, std::uint64_t seed,
                                                            std::int64_t stamp_ns);

// A GnssRawEpoch with `satellites` satellites of `signals` signals each (benchmarks).
void fill_raw_epoch(google::protobuf::Message& epoch, int satellites, int signals, std::int64_t stamp_ns);

// Differences between two messages as text, empty when equal.
std::string difference(const google::protobuf::Message& a, const google::protobuf::Message& b);

}  // namespace coopnav::bus::testing
