// The services' log: text as operators read it, JSON lines that a parser accepts whatever the text.
#include "coopnav/services/log.hpp"

#include <gtest/gtest.h>

namespace coopnav::services {
namespace {

TEST(ServiceLog, JsonStringEscapesWhatJsonForbidsAndKeepsUtf8) {
  EXPECT_EQ(json_string("plain"), "\"plain\"");
  EXPECT_EQ(json_string("a \"quote\" and \\ back"), "\"a \\\"quote\\\" and \\\\ back\"");
  EXPECT_EQ(json_string("line\nbreak\ttab"), "\"line\\nbreak\\ttab\"");
  EXPECT_EQ(json_string(std::string("nul\0x", 5)), "\"nul\\u0000x\"");
  EXPECT_EQ(json_string("\xc2\xb0 deg"), "\"\xc2\xb0 deg\"");  // a degree sign stays as it is
  EXPECT_EQ(json_string("bad \xff byte"), "\"bad \\ufffd byte\"");
  EXPECT_EQ(json_string("cut \xe2\x82"), "\"cut \\ufffd\\ufffd\"");
}

TEST(ServiceLog, FormatIsParsedOrRefused) {
  EXPECT_EQ(parse_log_format("json"), LogFormat::json);
  EXPECT_EQ(parse_log_format("text"), LogFormat::text);
  EXPECT_THROW(parse_log_format("xml"), std::invalid_argument);
}

TEST(ServiceLog, JsonLineCarriesServiceLevelAndMessage) {
  set_log_format(LogFormat::json);
  ::testing::internal::CaptureStdout();
  log_info("estimator", "aligned at t=\"1.0\" s");
  const std::string line = ::testing::internal::GetCapturedStdout();
  set_log_format(LogFormat::text);
  EXPECT_EQ(line.rfind("{\"unix_ns\":", 0), 0u) << line;
  EXPECT_NE(
      line.find(",\"service\":\"estimator\",\"level\":\"info\",\"msg\":\"aligned at t=\\\"1.0\\\" s\"}\n"),
      std::string::npos)
      << line;
  ::testing::internal::CaptureStdout();
  log_info("estimator", "aligned");
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "estimator: aligned\n");
}

}  // namespace
}  // namespace coopnav::services
