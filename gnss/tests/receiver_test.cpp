// RTKLIB's UBX and RTCM 3 decoders behind ReceiverDecoder, on a real u-blox
// ZED-F9P log (Spirent-simulated GPS + Galileo, 15 min static, 1644 RXM-RAWX and
// 6702 RXM-SFRBX messages), and on random, truncated and corrupted bytes.
#include "coopnav/gnss/receiver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

std::optional<std::filesystem::path> ubx_log() {
  return testing::data_file(testing::shared_data_dir(),
                            "gnss/instinct_ublox_f9p/Spirent_F9P_static_15min_GE.ubx");
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// An independent reading of the log's UBX frames: RXM-RAWX epochs with
// measurements and their GPS L1 C/A + Galileo E1 signals (those RTKLIB b34 keeps;
// it drops GPS L5 and Galileo E5a from RAWX).
struct RawxCensus {
  std::size_t epochs_with_measurements = 0;
  std::size_t l1_e1_signals = 0;
};

RawxCensus census(const std::vector<std::uint8_t>& d) {
  RawxCensus c;
  std::size_t i = 0;
  while (i + 8 <= d.size()) {
    if (d[i] != 0xB5 || d[i + 1] != 0x62) {
      ++i;
      continue;
    }
    const std::size_t len = d[i + 4] | (d[i + 5] << 8);
    if (i + 8 + len > d.size()) break;
    if (d[i + 2] == 0x02 && d[i + 3] == 0x15 && len >= 16) {
      const std::uint8_t* p = d.data() + i + 6;
      const int num_meas = p[11];
      if (num_meas > 0) ++c.epochs_with_measurements;
      for (int k = 0; k < num_meas && 16u + 32u * static_cast<unsigned>(k + 1) <= len; ++k) {
        const int gnss_id = p[16 + 32 * k + 20], sig_id = p[16 + 32 * k + 22];
        c.l1_e1_signals += (gnss_id == 0 && sig_id == 0) || (gnss_id == 2 && (sig_id == 0 || sig_id == 1));
      }
    }
    i += 8 + len;
  }
  return c;
}

struct Decoded {
  std::vector<ObservationEpoch> epochs;
  std::size_t ephemerides = 0;
};

void collect(ReceiverDecoder& decoder, Decoded* out) {
  decoder.on_epoch([out](const ObservationEpoch& e) { out->epochs.push_back(e); });
  decoder.on_ephemeris([out](const Ephemeris&) { ++out->ephemerides; });
}

bool same_epoch(const ObservationEpoch& a, const ObservationEpoch& b) {
  if (a.t_gps_ns != b.t_gps_ns || a.satellites.size() != b.satellites.size()) return false;
  for (std::size_t i = 0; i < a.satellites.size(); ++i) {
    const auto& x = a.satellites[i];
    const auto& y = b.satellites[i];
    if (!(x.satellite == y.satellite)) return false;
    for (int f = 0; f < kSignalSlots; ++f) {
      const auto& s = x.signals[static_cast<std::size_t>(f)];
      const auto& t = y.signals[static_cast<std::size_t>(f)];
      if (s.pseudorange_m != t.pseudorange_m || s.carrier_phase_cycles != t.carrier_phase_cycles ||
          s.doppler_hz != t.doppler_hz || s.cn0_millidbhz != t.cn0_millidbhz ||
          s.loss_of_lock != t.loss_of_lock || s.rtklib_code != t.rtklib_code ||
          s.lock_time_s != t.lock_time_s) {
        return false;
      }
    }
  }
  return true;
}

TEST(UbxDecoder, F9pLogGivesTheExpectedEpochsAndSatellites) {
  const auto path = ubx_log();
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P UBX log (../shared/data/gnss/instinct_ublox_f9p)");
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  Decoded out;
  collect(decoder, &out);
  decoder.decode_file(path->string());
  const DecoderCounters& c = decoder.counters();
  const RawxCensus expected = census(read_bytes(*path));
  ASSERT_GT(expected.epochs_with_measurements, 900u);  // 1644 RAWX, the first ones before tracking started
  EXPECT_EQ(out.epochs.size(), expected.epochs_with_measurements);
  EXPECT_EQ(c.epochs, out.epochs.size());
  EXPECT_EQ(c.bytes, std::filesystem::file_size(*path));
  EXPECT_EQ(c.backwards_epochs, 0u);
  double satellites = 0;
  int gps = 0, galileo = 0;
  for (const auto& e : out.epochs) {
    satellites += static_cast<double>(e.satellites.size());
    for (const auto& s : e.satellites) {
      gps += s.satellite.system == Constellation::gps;
      galileo += s.satellite.system == Constellation::galileo;
    }
  }
  const double per_epoch = satellites / static_cast<double>(out.epochs.size());
  std::printf(
      "UBX F9P: %zu epochs, %.2f satellites per epoch (GPS %d, Galileo %d records), %zu ephemerides, "
      "%llu decode errors\n",
      out.epochs.size(), per_epoch, gps, galileo, out.ephemerides,
      static_cast<unsigned long long>(c.decode_errors));
  EXPECT_EQ(static_cast<std::size_t>(satellites), expected.l1_e1_signals);  // one L1/E1 signal per satellite
  EXPECT_GT(per_epoch, 12.0);
  EXPECT_GT(gps, 0);
  EXPECT_GT(galileo, 0);
  EXPECT_GT(out.ephemerides, 8u);
  // 1 Hz, strictly increasing time tags; lock time reported by the receiver grows.
  for (std::size_t i = 1; i < out.epochs.size(); ++i) {
    EXPECT_GT(out.epochs[i].t_gps_ns, out.epochs[i - 1].t_gps_ns);
  }
  double longest_lock_s = 0;
  for (const auto& e : out.epochs) {
    for (const auto& s : e.satellites) longest_lock_s = std::max(longest_lock_s, s.signals[0].lock_time_s);
  }
  EXPECT_GT(longest_lock_s, 10.0);
}

TEST(UbxDecoder, ByteByByteStreamingEqualsFileReading) {
  const auto path = ubx_log();
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P UBX log");
  ReceiverDecoder from_file(ReceiverFormat::ubx);
  Decoded a;
  collect(from_file, &a);
  from_file.decode_file(path->string());

  const std::vector<std::uint8_t> bytes = read_bytes(*path);
  ReceiverDecoder streamed(ReceiverFormat::ubx);
  Decoded b;
  collect(streamed, &b);
  // Pieces of every size, down to single bytes, as a serial port delivers them.
  std::mt19937 rng(42);
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t piece = std::min<std::size_t>(bytes.size() - at, rng() % 3 == 0 ? 1 : rng() % 700);
    streamed.feed(std::span<const std::uint8_t>(bytes.data() + at, piece));
    at += piece;
  }
  ASSERT_EQ(a.epochs.size(), b.epochs.size());
  for (std::size_t i = 0; i < a.epochs.size(); ++i)
    ASSERT_TRUE(same_epoch(a.epochs[i], b.epochs[i])) << "epoch " << i;
  EXPECT_EQ(a.ephemerides, b.ephemerides);
  EXPECT_EQ(from_file.counters().bytes, streamed.counters().bytes);
  EXPECT_EQ(from_file.navigation().ephemeris_count(), streamed.navigation().ephemeris_count());
}

TEST(UbxDecoder, SppSolvesTheF9pEpochs) {
  const auto path = ubx_log();
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P UBX log");
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  Decoded out;
  collect(decoder, &out);
  decoder.decode_file(path->string());
  // Solve each epoch with the ephemerides decoded up to the end of the log.
  std::vector<SppFix> fixes;
  for (const auto& e : out.epochs) {
    if (auto fix = solve_spp(e, decoder.navigation())) fixes.push_back(*fix);
  }
  ASSERT_GT(fixes.size(), out.epochs.size() * 9 / 10);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : fixes) mean += f.r_ecef_m;
  mean /= static_cast<double>(fixes.size());
  double scatter2 = 0;
  for (const auto& f : fixes) scatter2 += (f.r_ecef_m - mean).squaredNorm();
  const double scatter = std::sqrt(scatter2 / static_cast<double>(fixes.size()));
  const SppFix& last = fixes.back();
  std::printf("UBX F9P SPP: %zu/%zu epochs, lat %.6f lon %.6f h %.1f m, 3D scatter %.2f m\n", fixes.size(),
              out.epochs.size(), core::rad_to_deg(last.lat_rad), core::rad_to_deg(last.lon_rad),
              last.height_m, scatter);
  EXPECT_GT(mean.norm(), 6.3e6);  // on the Earth's surface
  EXPECT_LT(mean.norm(), 6.4e6);
  EXPECT_LT(scatter, 10.0);  // a static receiver
  EXPECT_GE(last.satellites_used, 5);
}

TEST(UbxDecoder, TimeGoingBackwardsIsCountedAndDropped) {
  const auto path = ubx_log();
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P UBX log");
  std::vector<std::uint8_t> bytes = read_bytes(*path);
  bytes.resize(bytes.size() / 4);
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  Decoded out;
  collect(decoder, &out);
  decoder.feed(bytes);
  const std::size_t first = out.epochs.size();
  ASSERT_GT(first, 100u);
  decoder.feed(bytes);  // the same stretch of log again: every epoch is in the past
  EXPECT_EQ(out.epochs.size(), first);
  EXPECT_GE(decoder.counters().backwards_epochs, first - 1);
}

TEST(UbxDecoder, CorruptedAndTruncatedLogLosesOnlyTheDamagedMessages) {
  const auto path = ubx_log();
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P UBX log");
  const std::vector<std::uint8_t> clean = read_bytes(*path);
  std::mt19937 rng(7);
  std::vector<std::uint8_t> damaged = clean;
  for (int i = 0; i < 200; ++i) damaged[rng() % damaged.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
  damaged.resize(damaged.size() - 1234);  // cut in the middle of a message
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  Decoded out;
  collect(decoder, &out);
  decoder.feed(damaged);
  const DecoderCounters& c = decoder.counters();
  std::printf("damaged UBX: %zu epochs , %llu decode errors, %llu backwards, %llu rejected signals\n",
              out.epochs.size(), static_cast<unsigned long long>(c.decode_errors),
              static_cast<unsigned long long>(c.backwards_epochs),
              static_cast<unsigned long long>(c.rejected_signals));
  EXPECT_GT(c.decode_errors, 50u);  // checksums catch the flipped bytes
  const std::size_t clean_epochs = census(clean).epochs_with_measurements;
  EXPECT_GT(out.epochs.size(), clean_epochs - 200);  // at most one epoch per flipped byte
  EXPECT_LT(out.epochs.size(), clean_epochs);
  for (const auto& e : out.epochs) {
    for (const auto& s : e.satellites) {
      for (const auto& sig : s.signals) {
        EXPECT_TRUE(std::isfinite(sig.pseudorange_m) && std::isfinite(sig.carrier_phase_cycles));
      }
    }
  }
}

TEST(ReceiverDecoder, RandomBytesNeverCrashAndAreCounted) {
  for (ReceiverFormat format : {ReceiverFormat::ubx, ReceiverFormat::rtcm3}) {
    std::mt19937 rng(format == ReceiverFormat::ubx ? 1 : 2);
    std::vector<std::uint8_t> noise(1 << 20);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    // Sprinkle sync words so that the decoders try to parse frames.
    for (std::size_t i = 0; i + 2 < noise.size(); i += 97) {
      if (format == ReceiverFormat::ubx) {
        noise[i] = 0xB5;
        noise[i + 1] = 0x62;
      } else {
        noise[i] = 0xD3;
        noise[i + 1] = 0x00;
      }
    }
    ReceiverDecoder decoder(format);
    Decoded out;
    collect(decoder, &out);
    decoder.feed(noise);
    EXPECT_EQ(decoder.counters().bytes, noise.size());
    EXPECT_GT(decoder.counters().decode_errors, 0u) << (format == ReceiverFormat::ubx ? "ubx" : "rtcm3");
    EXPECT_EQ(decoder.counters().epochs, out.epochs.size());
  }
}

TEST(ReceiverDecoder, MissingFileIsAClearError) {
  ReceiverDecoder decoder(ReceiverFormat::ubx);
  EXPECT_THROW(decoder.decode_file("/nonexistent/log.ubx"), std::runtime_error);
}

}  // namespace
}  // namespace coopnav::gnss
