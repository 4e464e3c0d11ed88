#include <dds/dds.h>

#include <string>

namespace coopnav::bus::cyclone {

std::string probe_participant(int domain, const std::string& config_xml) {
  const dds_entity_t dom = dds_create_domain(static_cast<dds_domainid_t>(domain), config_xml.c_str());
  if (dom < 0) return std::string("dds_create_domain failed: ") + dds_strretcode(dom);
  const dds_entity_t participant =
      dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  std::string reason;
  if (participant < 0) {
    reason = std::string("dds_create_participant failed: ") + dds_strretcode(participant);
  } else {
    dds_guid_t guid;
    if (dds_get_guid(participant, &guid) != DDS_RETCODE_OK) reason = "participant has no GUID";
  }
  dds_delete(dom);
  return reason;
}

}  // namespace coopnav::bus::cyclone
