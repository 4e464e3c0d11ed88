// DDS vendor selection and the network scope every participant starts with.
#pragma once

#include <string>
#include <string_view>

namespace coopnav::bus {

// inproc: no DDS; the buses of one process on one domain id (coopnav/bus/inproc.hpp).
enum class Vendor { cyclone, fastdds, inproc };

// "cyclone", "fastdds" or "inproc"; throws std::invalid_argument naming the accepted values.
Vendor parse_vendor(std::string_view name);
std::string_view to_string(Vendor v);

// The built-in loopback-only configuration (deploy/dds/loopback/), as XML text; empty for inproc.
std::string_view loopback_config_xml(Vendor v);

// Reads a DDS configuration file; an empty path gives the loopback default.
// Throws std::runtime_error naming the file when it cannot be read.
std::string load_config_xml(Vendor v, const std::string& path);

// Creates one participant on `domain` with the configuration, checks that it is
// alive, and deletes it. Returns an empty string on success, else the reason.
std::string probe_participant(Vendor v, int domain, const std::string& config_xml);

}  // namespace coopnav::bus
