// The schema of a coopnav topic as MCAP carries it: encoding "protobuf", the message's full
// name, and a binary FileDescriptorSet holding its .proto file and every file it imports
// (dependencies first), so that a reader decodes it with nothing but the recording.
#pragma once

#include <string>
#include <string_view>

namespace coopnav::record {

// The FileDescriptorSet of a coopnav.v1 message, by its full name (as the topic table names
// it, e.g. "coopnav.v1.NavState", or a standard one, "foxglove.LocationFix"). Throws std::invalid_argument
// for an unknown name.
std::string file_descriptor_set(std::string_view message_type);

}  // namespace coopnav::record
