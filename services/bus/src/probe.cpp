#include "coopnav/bus/vendor.hpp"

namespace coopnav::bus {
namespace cyclone {
std::string probe_participant(int domain, const std::string& config_xml);
}
namespace fastdds {
std::string probe_participant(int domain, const std::string& config_xml);
}

std::string probe_participant(Vendor v, int domain, const std::string& config_xml) {
  switch (v) {
    case Vendor::cyclone:
      return cyclone::probe_participant(domain, config_xml);
    case Vendor::fastdds:
      return fastdds::probe_participant(domain, config_xml);
    case Vendor::inproc:
      return "";  // nothing to probe: no network, no configuration
  }
  return "unknown vendor";
}

}  // namespace coopnav::bus
