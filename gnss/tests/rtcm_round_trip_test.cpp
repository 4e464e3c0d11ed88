// RTCM 3 through ReceiverDecoder: the F9P's observations and ephemerides
// encoded with RTKLIB's own RTCM 3 encoder (MSM7 1077 / 1097, 1019, 1046), then
// decoded as a byte stream; values agree to the message resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "coopnav/gnss/receiver.hpp"
#include "coopnav/testing/data.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

struct Encoder {
  rtcm_t rtcm;
  std::vector<std::uint8_t> bytes;
  Encoder() { init_rtcm(&rtcm); }
  ~Encoder() { free_rtcm(&rtcm); }
  void emit(int type, int sync) {
    if (gen_rtcm3(&rtcm, type, 0, sync)) bytes.insert(bytes.end(), rtcm.buff, rtcm.buff + rtcm.nbyte);
  }
};

TEST(Rtcm3Decoder, F9pObservationsSurviveEncodingAndStreaming) {
  const auto path = testing::data_file(testing::shared_data_dir(),
                                       "gnss/instinct_ublox_f9p/Spirent_F9P_static_15min_GE.ubx");
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P UBX log");
  ReceiverDecoder ubx(ReceiverFormat::ubx);
  std::vector<ObservationEpoch> source;
  ubx.on_epoch([&](const ObservationEpoch& e) {
    if (source.size() < 120) source.push_back(e);
  });
  ubx.decode_file(path->string());
  ASSERT_EQ(source.size(), 120u);

  auto enc = std::make_unique<Encoder>();  // rtcm_t is large
  // Ephemerides first, as a reference station sends them.
  std::size_t ephemerides = 0;
  for (const Ephemeris& e : ubx.navigation().ephemerides()) {
    const auto* k = std::get_if<KeplerEphemeris>(&e);
    if (k == nullptr) continue;
    eph_t eph{};
    ASSERT_TRUE(rtk::to_eph(*k, &eph));
    enc->rtcm.ephsat = eph.sat;
    enc->rtcm.ephset = 0;
    enc->rtcm.nav.eph[eph.sat - 1] = eph;
    const std::size_t before = enc->bytes.size();
    enc->emit(k->satellite.system == Constellation::gps ? 1019 : 1046, 0);
    ephemerides += enc->bytes.size() > before;
  }
  ASSERT_GT(ephemerides, 8u);
  for (const ObservationEpoch& e : source) {
    enc->rtcm.obs.n = rtk::to_obsd_epoch(e, enc->rtcm.obs.data, MAXOBS);
    enc->rtcm.time = rtk::to_gtime(e.t_gps_ns);
    enc->emit(1077, 1);  // more messages of this epoch follow
    enc->emit(1097, 0);
  }

  ReceiverDecoder decoder(ReceiverFormat::rtcm3);
  decoder.set_approximate_time(source.front().t_gps_ns + 3 * 86400 * kNsPerSecond);  // a 2023 log
  std::vector<ObservationEpoch> decoded;
  std::size_t decoded_ephemerides = 0;
  decoder.on_epoch([&](const ObservationEpoch& e) { decoded.push_back(e); });
  decoder.on_ephemeris([&](const Ephemeris&) { ++decoded_ephemerides; });
  std::mt19937 rng(3);
  for (std::size_t at = 0; at < enc->bytes.size();) {
    const std::size_t piece = std::min<std::size_t>(enc->bytes.size() - at, 1 + rng() % 200);
    decoder.feed(std::span<const std::uint8_t>(enc->bytes.data() + at, piece));
    at += piece;
  }
  EXPECT_EQ(decoder.counters().decode_errors, 0u);
  EXPECT_EQ(decoded_ephemerides, ephemerides);
  ASSERT_EQ(decoded.size(), source.size());
  double worst_range_m = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    // Both MSM7 messages of the epoch give one epoch; time tags agree to the 1 ms MSM resolution.
    EXPECT_LE(std::llabs(decoded[i].t_gps_ns - source[i].t_gps_ns), 1'000'000);
    std::map<int, const SatelliteObservation*> by_sat;
    for (const auto& s : source[i].satellites) by_sat[rtk::to_rtklib_sat(s.satellite)] = &s;
    EXPECT_EQ(decoded[i].satellites.size(), source[i].satellites.size());
    for (const auto& s : decoded[i].satellites) {
      const auto it = by_sat.find(rtk::to_rtklib_sat(s.satellite));
      ASSERT_NE(it, by_sat.end()) << to_string(s.satellite);
      const double diff = std::fabs(s.signals[0].pseudorange_m - it->second->signals[0].pseudorange_m);
      worst_range_m = std::max(worst_range_m, diff);
      EXPECT_NEAR(s.signals[0].doppler_hz, it->second->signals[0].doppler_hz, 0.01);
      EXPECT_NEAR(s.signals[0].cn0_dbhz(), it->second->signals[0].cn0_dbhz(), 0.07);
    }
  }
  std::printf("RTCM3: %zu epochs, %zu ephemerides, %zu bytes, worst pseudorange difference %.4f m\n",
              decoded.size(), decoded_ephemerides, enc->bytes.size(), worst_range_m);
  EXPECT_LT(worst_range_m, 0.01);

  // The same stream with bytes flipped: CRC failures are counted.
  std::vector<std::uint8_t> damaged = enc->bytes;
  for (int k = 0; k < 30; ++k) damaged[rng() % damaged.size()] ^= 0x5A;
  ReceiverDecoder damaged_decoder(ReceiverFormat::rtcm3);
  damaged_decoder.set_approximate_time(source.front().t_gps_ns);
  damaged_decoder.feed(damaged);
  EXPECT_GT(damaged_decoder.counters().decode_errors, 0u);
  EXPECT_LT(damaged_decoder.counters().epochs, source.size() + 1);
}

}  // namespace
}  // namespace coopnav::gnss
