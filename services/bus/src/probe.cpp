#include "coopnav/bus/vendor.hpp"

namespace coopnav::bus {
namespace cyclone { std::string probe_participant(int domain, const std::string& config_xml); }
namespace fastdds { std::string probe_participant(int domain, const std::string& config_xml); }

std::string probe_participant(Vendor v, int domain, const std::string& config_xml) {
  return v == Vendor::cyclone ? cyclone::probe_participant(domain, config_xml)
                              : fastdds::probe_participant(domain, config_xml);
}

}  // namespace coopnav::bus
