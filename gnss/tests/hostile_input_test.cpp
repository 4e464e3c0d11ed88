// Receiver bytes and RINEX files crafted against RTKLIB 2.4.3's decoders (upstream RTKLIB issues
// #796-#799): coopnav refuses them before RTKLIB reads them, and counts or reports the refusal.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "coopnav/gnss/receiver.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "rtklib_abi.hpp"

namespace coopnav::gnss {
namespace {

// One RTCM 3 frame (preamble, length, payload, CRC-24Q) whose payload starts with `type`; `fill`
// writes the rest of the payload from bit 12.
std::vector<std::uint8_t> rtcm3_frame(unsigned type, std::size_t payload_bytes,
                                      void (*fill)(std::uint8_t* payload) = nullptr) {
  std::vector<std::uint8_t> f(3 + payload_bytes + 3, 0);
  f[0] = 0xD3;
  setbitu(f.data(), 14, 10, static_cast<unsigned>(payload_bytes));
  setbitu(f.data(), 24, 12, type);
  if (fill) fill(f.data() + 3);
  const unsigned crc = rtk_crc24q(f.data(), static_cast<int>(3 + payload_bytes));
  setbitu(f.data(), static_cast<int>((3 + payload_bytes) * 8), 24, crc);
  return f;
}

TEST(HostileRtcm3, DescriptorLengthsBeyondRtklibsFieldsAreRefusedBeforeRtklib) {
  // GIVEN a type 1033 frame (receiver and antenna descriptors) declaring a 255-byte antenna
  // descriptor, and a 1007 frame doing the same: RTKLIB would copy 255 bytes into a 64-byte field
  const auto long_1033 = rtcm3_frame(1033, 300, [](std::uint8_t* p) { setbitu(p, 24, 8, 255); });
  const auto long_1007 = rtcm3_frame(1007, 300, [](std::uint8_t* p) { setbitu(p, 24, 8, 255); });
  // and an SSR code-bias message (1059), which coopnav does not use
  const auto ssr = rtcm3_frame(1059, 40);
  ReceiverDecoder decoder(ReceiverFormat::rtcm3);
  // WHEN they arrive byte by byte
  for (const auto* frame : {&long_1033, &long_1007, &ssr})
    for (std::uint8_t b : *frame) decoder.feed({&b, 1});
  // THEN each is refused and counted, none reaches RTKLIB's decoders (no decode error either)
  EXPECT_EQ(decoder.counters().refused_messages, 3u);
  EXPECT_EQ(decoder.counters().decode_errors, 0u);
}

TEST(HostileRtcm3, AFrameWithABadCrcIsStillADecodeErrorNotARefusal) {
  // GIVEN a 1033 frame whose CRC does not hold
  auto frame = rtcm3_frame(1033, 20);
  frame.back() ^= 0xFF;
  ReceiverDecoder decoder(ReceiverFormat::rtcm3);
  // WHEN it is fed
  decoder.feed(frame);
  // THEN it is the corruption that is counted
  EXPECT_EQ(decoder.counters().refused_messages, 0u);
  EXPECT_EQ(decoder.counters().decode_errors, 1u);
}

std::string header_line(const std::string& content, const std::string& label) {
  std::string l = content;
  l.resize(60, ' ');
  return l + label + "\n";
}

std::string write_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(HostileRinex, AnEpochOfMoreSatellitesThanRtklibReadsIsRefusedWithTheLine) {
  // GIVEN RINEX 3 and RINEX 2 files whose second epoch lists 120 satellites (RTKLIB reads 96)
  std::string v3 = header_line("     3.02           OBSERVATION DATA    M", "RINEX VERSION / TYPE") +
                   header_line("G    1 C1C", "SYS / # / OBS TYPES") + header_line("", "END OF HEADER");
  v3 += "> 2020 01 01 00 00  0.0000000  0  1\nG01  20000000.000\n";
  v3 += "> 2020 01 01 00 00  1.0000000  0120\n";
  for (int i = 0; i < 120; ++i) v3 += "G01  20000000.000\n";
  std::string v2 = header_line("     2.11           OBSERVATION DATA    G", "RINEX VERSION / TYPE") +
                   header_line("     1    C1", "# / TYPES OF OBSERV") + header_line("", "END OF HEADER");
  v2 += " 20  1  1  0  0  0.0000000  0  1G01\n  20000000.000\n";
  v2 += " 20  1  1  0  0  1.0000000  0120";
  for (int i = 0; i < 120; ++i) v2 += (i > 0 && i % 12 == 0 ? "\n" + std::string(32, ' ') + "G01" : "G01");
  v2 += "\n";
  for (int i = 0; i < 120; ++i) v2 += "  20000000.000\n";
  const std::string p3 = write_file("coopnav-hostile-v3.obs", v3),
                    p2 = write_file("coopnav-hostile-v2.obs", v2);
  // WHEN they are read, THEN each is refused naming the line of the epoch
  for (const auto& [path, line] : {std::pair{p3, "line 6"}, std::pair{p2, "line 6"}}) {
    try {
      (void)read_rinex_observations(path);
      ADD_FAILURE() << path << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(line), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("120 satellites"), std::string::npos) << e.what();
    }
  }
  // AND the RINEX 3 file without that epoch is read
  const std::string q3 = write_file("coopnav-hostile-ok.obs", v3.substr(0, v3.find("> 2020 01 01 00 00  1")));
  EXPECT_EQ(read_rinex_observations(q3).epochs.size(), 1u);
  for (const auto& p : {p3, p2, q3}) std::filesystem::remove(p);
}

}  // namespace
}  // namespace coopnav::gnss
