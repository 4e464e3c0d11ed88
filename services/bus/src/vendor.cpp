#include "coopnav/bus/vendor.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "loopback_configs.hpp"

namespace coopnav::bus {

Vendor parse_vendor(std::string_view name) {
  if (name == "cyclone") return Vendor::cyclone;
  if (name == "fastdds") return Vendor::fastdds;
  if (name == "inproc") return Vendor::inproc;
  throw std::invalid_argument("unknown DDS vendor '" + std::string(name) +
                              "' (expected cyclone, fastdds or inproc)");
}

std::string_view to_string(Vendor v) {
  switch (v) {
    case Vendor::cyclone:
      return "cyclone";
    case Vendor::fastdds:
      return "fastdds";
    case Vendor::inproc:
      return "inproc";
  }
  return "?";
}

std::string_view loopback_config_xml(Vendor v) {
  switch (v) {
    case Vendor::cyclone:
      return kCycloneLoopbackXml;
    case Vendor::fastdds:
      return kFastddsLoopbackXml;
    case Vendor::inproc:
      return {};
  }
  return {};
}

std::string load_config_xml(Vendor v, const std::string& path) {
  if (v == Vendor::inproc) {
    if (!path.empty())
      throw std::runtime_error("the in-process bus takes no DDS configuration ('" + path + "')");
    return {};
  }
  if (path.empty()) return std::string(loopback_config_xml(v));
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read DDS configuration '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace coopnav::bus
