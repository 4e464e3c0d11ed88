// Both DDS libraries create and delete a real participant with the loopback
// configuration. Each test uses its own domain id.
#include <gtest/gtest.h>

#include "coopnav/bus/vendor.hpp"

namespace coopnav::bus {
namespace {

TEST(Participant, CycloneStartsOnLoopback) {
  EXPECT_EQ(probe_participant(Vendor::cyclone, 71, std::string(loopback_config_xml(Vendor::cyclone))), "");
}

TEST(Participant, FastddsStartsOnLoopback) {
  EXPECT_EQ(probe_participant(Vendor::fastdds, 72, std::string(loopback_config_xml(Vendor::fastdds))), "");
}

TEST(Participant, CorruptConfigIsReportedNotFatal) {
  EXPECT_NE(probe_participant(Vendor::cyclone, 73, "<CycloneDDS><Domain><General><Bogus>"), "");
  EXPECT_NE(probe_participant(Vendor::fastdds, 74, "<dds><profiles><participant"), "");
}

}  // namespace
}  // namespace coopnav::bus
