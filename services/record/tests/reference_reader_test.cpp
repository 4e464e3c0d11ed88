// Our recordings through the reference reader, @mcap/core (npm, tests/js): its indexed reader
// opens the file, reads every message with CRC checks, seeks by time and reads in reverse;
// its streaming reader reads it too; protobufjs decodes every message from the schemas in the
// file. A file cut in a chunk is read by its streaming reader up to the last complete chunk.
// Skips, with the reason, when node or tests/js/node_modules (scripts/setup: npm ci) is absent.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "coopnav/services/record/mcap_reader.hpp"
#include "coopnav/services/record/recorder.hpp"
#include "coopnav/testing/processes.hpp"
#include "sample_recording.hpp"

namespace coopnav::record {
namespace {

using namespace std::chrono_literals;
const std::filesystem::path kJs = std::filesystem::path(COOPNAV_SOURCE_DIR) / "tests" / "js";

std::string node_skip_reason() {
  if (!std::filesystem::exists(kJs / "node_modules" / "@mcap" / "core"))
    return kJs.string() + "/node_modules is absent (scripts/setup runs npm ci there)";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    return "node is not installed (scripts/setup installs nodejs)";
  return {};
}

// Runs the reference reader; returns its JSON line (empty on failure, reported).
std::string run_reader(const std::string& file, bool cut) {
  coopnav::testing::ProcessGroup group;
  std::vector<std::string> argv{"/usr/bin/env", "node", (kJs / "read_mcap.cjs").string(), file};
  if (cut) argv.push_back("--cut");
  auto& node = group.start(argv, "node");
  const auto exit = node.wait_exit(120s);
  EXPECT_EQ(exit, 0) << node.output();
  const auto lines = node.lines();
  return lines.empty() ? std::string() : lines.back();
}

long long number(const std::string& json, const std::string& key) {
  const auto p = json.find("\"" + key + "\":");
  if (p == std::string::npos) return -1;
  return std::stoll(json.substr(p + key.size() + 3));
}

TEST(McapReferenceReader, IndexedAndStreamingReadersDecodeEveryMessage) {
  if (const std::string why = node_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  bus::StepClock clock(testing::kStart);
  const std::string path = ::testing::TempDir() + "/mcap_reference_" + std::to_string(::getpid()) + ".mcap";
  std::size_t sent = 0, standard = 0;
  {
    bus::Bus rec_bus(testing::inproc(51, "recorder", clock));
    WriterOptions o;
    o.chunk_size_bytes = 16 * 1024;  // many chunks, so that the time window needs the index
    McapWriter writer(path, o);
    Recorder recorder(rec_bus, writer);
    sent = testing::publish_rounds(51, clock, 200).size();
    recorder.poll();
    standard = recorder.standard_written();  // LocationFix and FrameTransform beside them
    writer.close();
    ASSERT_GT(writer.stats().chunks, 10u);
  }
  const std::string out = run_reader(path, false);
  std::printf("reference reader: %s\n", out.c_str());
  ASSERT_NE(out.find("\"ok\":true"), std::string::npos) << out;
  EXPECT_EQ(number(out, "indexed"), static_cast<long long>(sent + standard));
  EXPECT_EQ(number(out, "stream"), static_cast<long long>(sent + standard));
  EXPECT_EQ(number(out, "reverse"), static_cast<long long>(sent + standard));
  EXPECT_GT(number(out, "window"), static_cast<long long>(sent / 4));
  EXPECT_EQ(number(out, "schemas"), static_cast<long long>(bus::topic_table().size() + 2));
  // The standard messages, decoded with their timestamps equal to the publish times: one
  // LocationFix per fix of each vehicle that has a position, one FrameTransform per baseline.
  EXPECT_EQ(number(out, "coopnav/location/chief") + number(out, "coopnav/location/deputy1") +
                number(out, "coopnav/tf"),
            static_cast<long long>(standard));
  EXPECT_EQ(number(out, "coopnav/tf"), 400);
  for (const bus::TopicSpec& s : bus::topic_table())
    EXPECT_EQ(number(out, std::string(s.name)), 400) << s.name << " in " << out;

  // Cut in the middle of a chunk: the streaming reader yields every complete chunk.
  const Summary summary = read_summary(path);
  const ChunkIndex& c = summary.chunk_indexes[summary.chunk_indexes.size() / 2];
  std::ifstream in(path, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  const std::string cut = path + ".cut";
  std::ofstream(cut, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(c.chunk_start_offset + c.chunk_length / 2));
  std::size_t ours = 0;
  const ReadResult r = read_mcap(cut, [&](const Message&, const Channel&) { ++ours; });
  ASSERT_TRUE(r.truncated);
  const std::string cut_out = run_reader(cut, true);
  std::printf("reference reader, cut file: %s\n", cut_out.c_str());
  ASSERT_NE(cut_out.find("\"ok\":true"), std::string::npos) << cut_out;
  EXPECT_EQ(number(cut_out, "stream"), static_cast<long long>(ours));
  EXPECT_GT(ours, 0u);
  EXPECT_NE(cut_out.find("\"stream_done\":false"), std::string::npos);
}

}  // namespace
}  // namespace coopnav::record
