// --source syntax, and the replay order of a RINEX source (RTKLIB's GEONET files).
#include "receiver_source.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "coopnav/gnss/rinex.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::cli {
namespace {

TEST(SourceSpec, ParsesEveryKind) {
  EXPECT_EQ(parse_source("sim").kind, SourceSpec::Kind::sim);
  const SourceSpec ubx = parse_source("ubx:/data/log.ubx");
  EXPECT_EQ(ubx.kind, SourceSpec::Kind::file);
  EXPECT_EQ(ubx.format, gnss::ReceiverFormat::ubx);
  EXPECT_EQ(ubx.path, "/data/log.ubx");
  EXPECT_EQ(parse_source("rtcm3:a:b.rtcm3").path, "a:b.rtcm3");
  EXPECT_EQ(parse_source("rtcm3:x").format, gnss::ReceiverFormat::rtcm3);
  const SourceSpec rinex = parse_source("rinex:base.obs,gps.nav,gal.nav");
  EXPECT_EQ(rinex.kind, SourceSpec::Kind::rinex);
  EXPECT_EQ(rinex.path, "base.obs");
  EXPECT_EQ(rinex.nav_files, (std::vector<std::string>{"gps.nav", "gal.nav"}));
  const SourceSpec serial = parse_source("serial:/dev/ttyACM0@460800", gnss::ReceiverFormat::rtcm3);
  EXPECT_EQ(serial.kind, SourceSpec::Kind::serial);
  EXPECT_EQ(serial.path, "/dev/ttyACM0");
  EXPECT_EQ(serial.baud, 460800);
  EXPECT_EQ(serial.format, gnss::ReceiverFormat::rtcm3);
  EXPECT_EQ(parse_source("serial:/dev/ttyUSB0").baud, 115200);
  const SourceSpec tcp = parse_source("tcp:192.168.1.20:5015");
  EXPECT_EQ(tcp.kind, SourceSpec::Kind::tcp);
  EXPECT_EQ(tcp.path, "192.168.1.20");
  EXPECT_EQ(tcp.port, 5015);
  EXPECT_EQ(parse_source("tcp:[::1]:2101").path, "::1");
  EXPECT_TRUE(tcp.live());
  EXPECT_TRUE(rinex.replayed());
}

TEST(SourceSpec, BadSyntaxIsAClearError) {
  for (const char* bad : {"", "ubx", "ubx:", "nmea:/dev/x", "tcp:host", "tcp:host:0", "tcp:host:70000",
                          "tcp:host:port", "serial:/dev/ttyS0@fast", "serial:@9600", "rinex:a.obs,,b.nav"}) {
    EXPECT_THROW(parse_source(bad), std::invalid_argument) << bad;
  }
  try {
    parse_source("nmea:/dev/x");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown kind 'nmea'"), std::string::npos) << e.what();
  }
}

TEST(ReceiverSource, MissingFilesAreClearErrors) {
  EXPECT_THROW(ReceiverSource(parse_source("ubx:/nonexistent/log.ubx"), 1, 0), std::runtime_error);
  EXPECT_THROW(ReceiverSource(parse_source("rinex:/nonexistent/a.obs"), 1, 0), std::runtime_error);
}

TEST(ReceiverSource, RinexReplaysEpochsInOrderWithEphemeridesWhenTransmitted) {
  const auto dir = testing::rtklib_test_data_dir();
  const auto obs = testing::data_file(dir, "rinex/07590920.05o");
  COOPNAV_REQUIRE_DATA(obs, "RTKLIB GEONET RINEX (scripts/setup)");
  const std::string nav = (*dir / "rinex/07590920.05n").string();
  ReceiverSource source(parse_source("rinex:" + obs->string() + "," + nav), 2, 0);
  const auto first = source.first_epoch_gps_ns();
  ASSERT_TRUE(first);
  const auto all = gnss::read_rinex_observations(obs->string(), 2);
  EXPECT_EQ(*first, all.epochs.front().t_gps_ns);
  std::vector<gnss::GpsTimeNs> epochs;
  std::size_t ephemerides = 0, at_start = 0;
  auto on_epoch = [&](const gnss::ObservationEpoch& e) {
    EXPECT_EQ(e.receiver, 2);
    epochs.push_back(e.t_gps_ns);
  };
  auto on_eph = [&](const gnss::Ephemeris&) { ++ephemerides; };
  // Before the first epoch is due: only the ephemerides already transmitted.
  EXPECT_TRUE(source.poll(*first - 1, 0, on_epoch, on_eph));
  EXPECT_TRUE(epochs.empty());
  at_start = ephemerides;
  EXPECT_GT(at_start, 4u);
  // Ten minutes on: the epochs up to then, in order.
  EXPECT_TRUE(source.poll(*first + 600'000'000'000, 0, on_epoch, on_eph));
  ASSERT_FALSE(epochs.empty());
  EXPECT_LE(epochs.back(), *first + 600'000'000'000);
  while (source.poll(std::numeric_limits<gnss::GpsTimeNs>::max(), 0, on_epoch, on_eph)) {
  }
  EXPECT_EQ(epochs.size(), all.epochs.size());
  for (std::size_t i = 1; i < epochs.size(); ++i) EXPECT_GT(epochs[i], epochs[i - 1]);
  EXPECT_GT(ephemerides, at_start);
  EXPECT_EQ(source.counters().decoder.epochs, epochs.size());
  EXPECT_EQ(source.counters().decoder.ephemerides, ephemerides);
  ASSERT_NE(source.navigation(), nullptr);
  EXPECT_LE(ephemerides, source.navigation()->ephemeris_count());  // none transmitted after the last epoch
}

}  // namespace
}  // namespace coopnav::cli
