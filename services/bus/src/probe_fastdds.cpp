#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <string>

namespace coopnav::bus::fastdds {

namespace dds = eprosima::fastdds::dds;

std::string probe_participant(int domain, const std::string& config_xml) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  // Profiles must be loaded before any default QoS is read.
  if (factory->load_XML_profiles_string(config_xml.c_str(), config_xml.size()) != ReturnCode_t::RETCODE_OK) {
    return "Fast DDS rejected the XML profile";
  }
  dds::DomainParticipant* participant =
      factory->create_participant_with_profile(static_cast<dds::DomainId_t>(domain), "coopnav_participant");
  if (participant == nullptr) return "create_participant_with_profile failed";
  std::string reason;
  if (participant->get_domain_id() != static_cast<dds::DomainId_t>(domain))
    reason = "participant on the wrong domain";
  if (factory->delete_participant(participant) != ReturnCode_t::RETCODE_OK)
    reason = "delete_participant failed";
  return reason;
}

}  // namespace coopnav::bus::fastdds
