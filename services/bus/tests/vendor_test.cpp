#include "coopnav/bus/vendor.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace coopnav::bus {
namespace {

TEST(Vendor, ParsesBothNamesAndRejectsOthers) {
  EXPECT_EQ(parse_vendor("cyclone"), Vendor::cyclone);
  EXPECT_EQ(parse_vendor("fastdds"), Vendor::fastdds);
  EXPECT_THROW(parse_vendor("opendds"), std::invalid_argument);
}

TEST(Vendor, LoopbackConfigsStayOnLoopback) {
  const std::string cyclone(loopback_config_xml(Vendor::cyclone));
  EXPECT_NE(cyclone.find("<NetworkInterface name=\"lo\""), std::string::npos);
  EXPECT_NE(cyclone.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  const std::string fast(loopback_config_xml(Vendor::fastdds));
  EXPECT_NE(fast.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
  EXPECT_NE(fast.find("<address>127.0.0.1</address>"), std::string::npos);
}

TEST(Vendor, MissingConfigFileIsAClearError) {
  try {
    (void)load_config_xml(Vendor::cyclone, "/nonexistent/dds.xml");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dds.xml"), std::string::npos);
  }
}

}  // namespace
}  // namespace coopnav::bus
