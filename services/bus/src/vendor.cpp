#include <fstream>
#include <sstream>
#include <stdexcept>

#include "coopnav/bus/vendor.hpp"
#include "loopback_configs.hpp"

namespace coopnav::bus {

Vendor parse_vendor(std::string_view name) {
  if (name == "cyclone") return Vendor::cyclone;
  if (name == "fastdds") return Vendor::fastdds;
  throw std::invalid_argument("unknown DDS vendor '" + std::string(name) + "' (expected cyclone or fastdds)");
}

std::string_view to_string(Vendor v) { return v == Vendor::cyclone ? "cyclone" : "fastdds"; }

std::string_view loopback_config_xml(Vendor v) {
  return v == Vendor::cyclone ? kCycloneLoopbackXml : kFastddsLoopbackXml;
}

std::string load_config_xml(Vendor v, const std::string& path) {
  if (path.empty()) return std::string(loopback_config_xml(v));
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read DDS configuration '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace coopnav::bus
