// The standard Foxglove messages made from coopnav's, so that Foxglove (and Lichtblick) show a
// flight in their Map and 3D panels: every gnss/fix as a foxglove.LocationFix on
// coopnav/location/<vehicle>, every cdgnss/baseline as a foxglove.FrameTransform on coopnav/tf
// (parent the chief, child the deputy, translation the baseline in ENU metres, as the 3D panel
// draws z up). Their timestamps are the source stamps, GPS time like every coopnav stamp.
// The .proto files come from npm @foxglove/schemas (idl/proto/foxglove/).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace coopnav::record {

struct StandardMessage {
  std::string topic;      // e.g. "coopnav/location/deputy1"
  std::string_view type;  // "foxglove.LocationFix" or "foxglove.FrameTransform"
  std::string bytes;      // serialized
};

inline constexpr std::string_view kLocationTopicPrefix = "coopnav/location/";
inline constexpr std::string_view kTransformTopic = "coopnav/tf";

// What a sample of the coopnav topic `topic` yields (nothing for other topics, or a payload that
// does not parse).
std::vector<StandardMessage> standard_messages(std::string_view topic, std::string_view payload);

}  // namespace coopnav::record
