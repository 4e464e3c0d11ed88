// Control requests and line framing (GIVEN/WHEN/THEN): what `--add` / `--remove` send, what the
// launcher accepts as a request, where its FIFO is, and how a byte stream becomes lines.
#include "coopnav/services/launch/control.hpp"

#include <gtest/gtest.h>

#include <string>

namespace coopnav::launch {
namespace {

TEST(Control, RequestsParseFromTheLinesTheClientSends) {
  // GIVEN the lines `--add deputy2 --vehicle-dds fastdds`, `--add deputy3` and `--remove deputy2` send
  const std::string add = format_control({ControlRequest::Verb::add, "deputy2", "fastdds"});
  const std::string add_default = format_control({ControlRequest::Verb::add, "deputy3", "cyclone"});
  const std::string remove = format_control({ControlRequest::Verb::remove, "deputy2", "cyclone"});
  // WHEN the launcher parses them (and a hand-typed one with extra blanks, without a vendor)
  const ParsedControl a = parse_control(add), d = parse_control(add_default), r = parse_control(remove);
  const ParsedControl typed = parse_control("  add \t deputy4  ");
  // THEN each is the request it was
  EXPECT_EQ(add, "add deputy2 fastdds");
  EXPECT_EQ(remove, "remove deputy2");
  ASSERT_TRUE(a.request && d.request && r.request && typed.request);
  EXPECT_EQ(a.request->verb, ControlRequest::Verb::add);
  EXPECT_EQ(a.request->vehicle, "deputy2");
  EXPECT_EQ(a.request->dds, "fastdds");
  EXPECT_EQ(d.request->dds, "cyclone");
  EXPECT_EQ(r.request->verb, ControlRequest::Verb::remove);
  EXPECT_EQ(typed.request->vehicle, "deputy4");
  EXPECT_EQ(typed.request->dds, "cyclone");
}

TEST(Control, LinesThatAreNoRequestSayWhy) {
  // GIVEN lines that are no request
  for (const char* line :
       {"", "add", "remove", "hello deputy1", "remove deputy1 fastdds", "add a fastdds more"}) {
    SCOPED_TRACE(line);
    // WHEN parsed
    const ParsedControl p = parse_control(line);
    // THEN there is no request, and the usage is the reason
    EXPECT_FALSE(p.request);
    EXPECT_EQ(p.error, "expected 'add ID [VENDOR]' or 'remove ID'");
  }
  EXPECT_EQ(parse_control("add deputy1 opendds").error, "vendor 'opendds': expected cyclone or fastdds");
}

TEST(Control, TheFifoIsTheGivenPathOrOnePerManifestInTheRuntimeDirectory) {
  // GIVEN a manifest name
  // WHEN the path is chosen with and without --control and $XDG_RUNTIME_DIR
  // THEN --control wins, then the runtime directory, then /tmp
  EXPECT_EQ(control_path("join-leave", "/x/ctl", "/run/user/1000"), "/x/ctl");
  EXPECT_EQ(control_path("join-leave", "", "/run/user/1000"), "/run/user/1000/coopnav-launch-join-leave.ctl");
  EXPECT_EQ(control_path("join-leave", "", ""), "/tmp/coopnav-launch-join-leave.ctl");
}

TEST(Control, ALineBufferSplitsAStreamAndDropsOverlongLinesWhole) {
  // GIVEN a buffer of lines up to 8 bytes
  LineBuffer b(8);
  // WHEN a line arrives in pieces, then an overlong line in pieces, then a good one and a partial one
  b.append("add d");
  EXPECT_FALSE(b.next_line());
  b.append("1\nremove");
  const auto first = b.next_line();
  EXPECT_FALSE(b.next_line());
  b.append(" deputy12345");  // "remove deputy12345" passes the limit before its newline
  EXPECT_FALSE(b.next_line());
  b.append("678\nadd d2\nadd");
  const auto second = b.next_line();
  // THEN the good lines come out whole, the overlong one is dropped and counted once
  ASSERT_TRUE(first && second);
  EXPECT_EQ(*first, "add d1");
  EXPECT_EQ(*second, "add d2");
  EXPECT_FALSE(b.next_line());
  EXPECT_EQ(b.overflows(), 1u);
  EXPECT_EQ(b.take_rest(), "add");
  EXPECT_EQ(b.take_rest(), "");
}

}  // namespace
}  // namespace coopnav::launch
