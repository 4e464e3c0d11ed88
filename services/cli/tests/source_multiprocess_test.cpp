// Recorded and live sources on the bus, every vehicle its own process and DDS participant.
// `coopnav gnss` on real receiver data:
//   - a RINEX pair (RTKLIB's GEONET 0759 / 3040, 3.3 km, L1 + L2, 30 s epochs) replayed by a
//     chief running --cdgnss and a deputy: the baselines on cdgnss/baseline equal those of
//     the batch gnss::CdgnssEngine over the same files;
//   - a u-blox UBX log (a ZED-F9P) served by the test over TCP on 127.0.0.1 (cut in two connections, so
//     the service reconnects) and over a pseudo-terminal as a serial device: epochs and SPP
//     fixes arrive on gnss/raw and gnss/fix, the decoder counts every epoch of the log;
//   - a corrupt stream (garbage interleaved with the frames): counted, not fatal.
// `coopnav sensors --source imu-csv:` on a recorded IMU log:
//   - the real walk recording (ICM-45686, ~152 Hz): every sample arrives on imu with its stamp,
//     rotated into the body frame by the mounting;
//   - a log with bad lines: each counted by reason, every good sample still published.
// Data replay on a shared simulated clock many times faster than real time.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/gnss/cdgnss_rinex.hpp"
#include "coopnav/gnss/receiver.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/testing/data.hpp"
#include "coopnav/testing/processes.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::ProcessGroup;
namespace gnss = coopnav::gnss;

const std::string kCoopnav = COOPNAV_EXE;
const std::string kListener = COOPNAV_LISTENER_EXE;

std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// "sim:START:RATE:ANCHOR": the clock every process of a replay shares, starting lead_s from now.
std::string shared_clock(std::int64_t start_gps_ns, double rate, double lead_s,
                         std::int64_t* anchor_ns = nullptr) {
  const std::int64_t anchor = unix_now_ns() + static_cast<std::int64_t>(lead_s * 1e9);
  if (anchor_ns) *anchor_ns = anchor;
  char r[32];
  std::snprintf(r, sizeof r, "%g", rate);
  return "sim:" + std::to_string(start_gps_ns) + ":" + r + ":" + std::to_string(anchor);
}

std::vector<std::string> fields(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

// The number after `key` in a summary line such as "... 12 decode errors ...": the token before it.
long long count_before(const std::string& line, const std::string& key) {
  const auto p = line.find(" " + key);
  if (p == std::string::npos) return -1;
  const auto start = line.rfind(' ', p - 1);
  return std::stoll(line.substr(start + 1, p - start - 1));
}

// The closing line of a source service ("... done: source ...").
std::optional<std::string> summary_line(const ChildProcess& p) {
  for (const std::string& l : p.lines())
    if (l.find(" done: source ") != std::string::npos) return l;
  return std::nullopt;
}

// After the sources ended: the last samples in flight arrive, then the listener stops.
void stop_listener(ProcessGroup& group, ChildProcess& listener) {
  std::this_thread::sleep_for(500ms);
  listener.signal(SIGTERM);
  EXPECT_EQ(listener.wait_exit(10s), 0) << group.report();
}

class GnssSources : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why)) {
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
    }
  }
};

TEST_F(GnssSources, RinexPairChiefCdgnssMatchesTheBatchEngine) {
  const auto dir = coopnav::testing::rtklib_test_data_dir();
  const auto base_obs = coopnav::testing::data_file(dir, "rinex/07590920.05o");
  const auto rover_obs = coopnav::testing::data_file(dir, "rinex/30400920.05o");
  COOPNAV_REQUIRE_DATA(base_obs, "RTKLIB GEONET RINEX (scripts/setup)");
  COOPNAV_REQUIRE_DATA(rover_obs, "RTKLIB GEONET RINEX (scripts/setup)");
  const std::string base_nav = (*dir / "rinex/07590920.05n").string(),
                    rover_nav = (*dir / "rinex/30400920.05n").string();
  constexpr int kDomain = 165;
  constexpr double kRate = 400.0;  // 57 min of 30 s epochs in about 9 s
  const std::int64_t start = gnss::read_rinex_observations(base_obs->string(), 2).epochs.front().t_gps_ns;
  const std::string clock = shared_clock(start, kRate, 4.0);
  const std::string domain = std::to_string(kDomain);

  ProcessGroup group;
  auto& listener =
      group.start({kListener, "--domain", domain, "--clock", clock, "--seconds", "60"}, "listener");
  ASSERT_TRUE(listener.wait_for_line("READY", 10s)) << group.report();
  auto& chief = group.start(
      {kCoopnav, "gnss", "--vehicle", "chief", "--cdgnss", "--domain", domain, "--clock", clock, "--source",
       "rinex:" + base_obs->string() + "," + base_nav, "--systems", "G", "--engine-timeout", "300"},
      "chief/gnss");
  auto& deputy =
      group.start({kCoopnav, "gnss", "--vehicle", "deputy3040", "--domain", domain, "--clock", clock,
                   "--source", "rinex:" + rover_obs->string() + "," + rover_nav, "--systems", "G"},
                  "deputy3040/gnss");
  EXPECT_EQ(deputy.wait_exit(40s), 0) << group.report();
  EXPECT_EQ(chief.wait_exit(20s), 0) << group.report();
  stop_listener(group, listener);

  // The batch engine on the same files with the same options (moving base, GPS L1 + L2).
  gnss::CdgnssOptions options;
  options.mode = gnss::CdgnssMode::moving_base;
  options.gps = true;
  options.galileo = false;
  const gnss::CdgnssRinexRun batch =
      gnss::run_cdgnss_rinex(base_obs->string(), rover_obs->string(), {base_nav, rover_nav}, options);
  std::map<std::int64_t, Eigen::Vector3d> expected;
  for (const auto& b : batch.baselines)
    if (b.status == gnss::FixStatus::fixed || b.status == gnss::FixStatus::float_ambiguities)
      expected[(b.t_gps_ns + 500'000) / 1'000'000] = b.r_sd_ned_m;
  ASSERT_GT(expected.size(), 100u);

  std::size_t live = 0, matched = 0;
  double max_diff_m = 0.0;
  for (const std::string& l : listener.lines()) {
    const auto f = fields(l);
    if (f.size() < 6 || f[0] != "BASELINE") continue;
    EXPECT_EQ(f[1], "deputy3040") << l;
    ++live;
    const std::int64_t key = (std::stoll(f[2]) + 500'000) / 1'000'000;
    const auto it = expected.find(key);
    if (it == expected.end()) continue;
    ++matched;
    const Eigen::Vector3d r(std::stod(f[3]), std::stod(f[4]), std::stod(f[5]));
    max_diff_m = std::max(max_diff_m, (r - it->second).cwiseAbs().maxCoeff());
  }
  std::printf(
      "GEONET pair live: %zu baselines on the bus, batch %zu, %zu matched, max |live - batch| %.2e m\n", live,
      expected.size(), matched, max_diff_m);
  // Every batch baseline was published live, at the same epochs, with the same values: the
  // same engine on the same epochs and navigation data (printed to 1e-6 m).
  EXPECT_EQ(live, expected.size()) << chief.output();
  EXPECT_EQ(matched, expected.size()) << chief.output();
  EXPECT_LT(max_diff_m, 2e-6);
  EXPECT_EQ(chief.count_lines("engine created for deputy3040"), 1u) << chief.output();
  // Dropped at most after the replays ended (the chief lingers for late epochs), with every baseline.
  EXPECT_LE(chief.count_lines("engine dropped for deputy3040"), 1u) << chief.output();
  for (const std::string& l : chief.lines()) {
    if (l.find("engine dropped for deputy3040") != std::string::npos) {
      EXPECT_NE(l.find("; " + std::to_string(expected.size()) + " baselines)"), std::string::npos) << l;
    }
  }
  // Both vehicles published raw epochs and SPP fixes with sigmas, and their ephemerides.
  std::size_t raw_chief = 0, raw_deputy = 0, fix_deputy = 0, eph = 0, status = 0;
  for (const std::string& l : listener.lines()) {
    const auto f = fields(l);
    if (f.empty()) continue;
    if (f[0] == "RAW") (f[1] == "chief" ? raw_chief : raw_deputy)++;
    if (f[0] == "FIX" && f[1] == "deputy3040") {
      ++fix_deputy;
      EXPECT_GT(std::stod(f[6]), 0.0) << l;  // sigma north
    }
    if (f[0] == "EPH") ++eph;
    if (f[0] == "STATUS") ++status;
  }
  EXPECT_EQ(raw_chief, batch.chief_epochs) << group.report();
  EXPECT_EQ(raw_deputy, batch.deputy_epochs) << group.report();
  EXPECT_GT(fix_deputy, batch.deputy_epochs * 9 / 10);
  EXPECT_GT(eph, 20u);
  EXPECT_GE(status, 2u);
  // Each vehicle's ionosphere model from its navigation file (latched), none taken: both have one.
  EXPECT_GE(listener.count_lines("EPH chief iono/GPS"), 1u) << listener.output();
  EXPECT_GE(listener.count_lines("EPH deputy3040 iono/GPS"), 1u) << listener.output();
  const auto summary = summary_line(chief);
  ASSERT_TRUE(summary) << chief.output();
  EXPECT_EQ(count_before(*summary, "ionosphere/UTC sets published"), 1) << *summary;
  EXPECT_EQ(count_before(*summary, "taken from deputies"), 0) << *summary;
}

// A chief whose receiver has not decoded the ionosphere model yet (GPS sends it once every
// 12.5 min; here: its navigation file without the ION ALPHA, ION BETA, DELTA-UTC and LEAP
// SECONDS lines) takes a deputy's.
TEST_F(GnssSources, ChiefWithoutIonosphereModelTakesTheDeputys) {
  const auto dir = coopnav::testing::rtklib_test_data_dir();
  const auto base_obs = coopnav::testing::data_file(dir, "rinex/07590920.05o");
  const auto rover_obs = coopnav::testing::data_file(dir, "rinex/30400920.05o");
  COOPNAV_REQUIRE_DATA(base_obs, "RTKLIB GEONET RINEX (scripts/setup)");
  COOPNAV_REQUIRE_DATA(rover_obs, "RTKLIB GEONET RINEX (scripts/setup)");
  const std::string base_nav = ::testing::TempDir() + "/no_iono_" + std::to_string(::getpid()) + ".05n";
  {
    std::ifstream in(*dir / "rinex/07590920.05n");
    std::ofstream out(base_nav);
    for (std::string line; std::getline(in, line);)
      if (line.find("ION ALPHA") == std::string::npos && line.find("ION BETA") == std::string::npos &&
          line.find("DELTA-UTC") == std::string::npos && line.find("LEAP SECONDS") == std::string::npos)
        out << line << "\n";
  }
  constexpr int kDomain = 178;
  const std::int64_t start = gnss::read_rinex_observations(base_obs->string(), 2).epochs.front().t_gps_ns;
  const std::string clock = shared_clock(start, 400.0, 4.0);
  const std::string domain = std::to_string(kDomain);
  ProcessGroup group;
  auto& listener =
      group.start({kListener, "--domain", domain, "--clock", clock, "--seconds", "60"}, "listener");
  ASSERT_TRUE(listener.wait_for_line("READY", 10s)) << group.report();
  // Ten minutes of data (1.5 s at 400x) are enough: the deputy's model is latched at its start.
  auto& chief = group.start({kCoopnav, "gnss", "--vehicle", "chief", "--cdgnss", "--domain", domain,
                             "--clock", clock, "--source", "rinex:" + base_obs->string() + "," + base_nav,
                             "--systems", "G", "--engine-timeout", "300", "--duration", "600"},
                            "chief/gnss");
  auto& deputy =
      group.start({kCoopnav, "gnss", "--vehicle", "deputy3040", "--domain", domain, "--clock", clock,
                   "--source", "rinex:" + rover_obs->string() + "," + (*dir / "rinex/30400920.05n").string(),
                   "--systems", "G", "--duration", "600"},
                  "deputy3040/gnss");
  EXPECT_EQ(deputy.wait_exit(30s), 0) << group.report();
  EXPECT_EQ(chief.wait_exit(20s), 0) << group.report();
  stop_listener(group, listener);
  std::remove(base_nav.c_str());
  const auto summary = summary_line(chief);
  ASSERT_TRUE(summary) << chief.output();
  std::printf("chief without an ionosphere model: %s\n", summary->c_str());
  EXPECT_EQ(count_before(*summary, "ionosphere/UTC sets published"), 0) << *summary;
  EXPECT_EQ(count_before(*summary, "taken from deputies"), 1) << *summary;
  EXPECT_EQ(listener.count_lines("EPH chief iono/GPS"), 0u) << listener.output();
  EXPECT_GE(listener.count_lines("EPH deputy3040 iono/GPS"), 1u) << listener.output();
  EXPECT_GT(count_before(*summary, "baselines,"), 0) << *summary;
}

// A real u-blox ZED-F9P log (Spirent-simulated GPS + Galileo, static, 1 Hz, RXM-RAWX + RXM-SFRBX).
std::optional<std::filesystem::path> ubx_path() {
  return coopnav::testing::data_file(coopnav::testing::shared_data_dir(),
                                     "gnss/instinct_ublox_f9p/Spirent_F9P_static_15min_GE.ubx");
}

// A UBX log, its epochs, and when each byte is due: bytes up to an RXM-RAWX epoch go out when
// the shared clock reaches that epoch.
struct UbxLog {
  std::vector<std::uint8_t> bytes;
  std::vector<std::pair<std::size_t, std::int64_t>> schedule;  // (end offset, GPS ns due)
  std::uint64_t epochs = 0, ephemerides = 0;
  std::int64_t first_ns = 0, last_ns = 0;
};

std::optional<UbxLog> load_ubx(std::size_t max_bytes) {
  auto path = ubx_path();
  if (!path) return std::nullopt;
  UbxLog log;
  std::ifstream in(*path, std::ios::binary);
  log.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  log.bytes.resize(std::min(log.bytes.size(), max_bytes));
  gnss::ReceiverDecoder d(gnss::ReceiverFormat::ubx);
  std::int64_t latest = 0;
  d.on_epoch([&](const gnss::ObservationEpoch& e) {
    latest = e.t_gps_ns;
    if (log.first_ns == 0) log.first_ns = e.t_gps_ns;
  });
  constexpr std::size_t kPiece = 512;
  for (std::size_t at = 0; at < log.bytes.size(); at += kPiece) {
    const std::size_t n = std::min(kPiece, log.bytes.size() - at);
    d.feed(std::span<const std::uint8_t>(log.bytes.data() + at, n));
    log.schedule.emplace_back(at + n, latest);
  }
  log.epochs = d.counters().epochs;
  log.ephemerides = d.counters().ephemerides;
  log.last_ns = latest;
  for (auto& [end, due] : log.schedule) due = due == 0 ? log.first_ns : due;
  return log;
}

bool write_all(int fd, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w <= 0) return false;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// Writes bytes [from, to) of the log to fd, each piece when the clock (anchor, rate) reaches it.
bool send_paced(int fd, const UbxLog& log, std::size_t from, std::size_t to, std::int64_t anchor_ns,
                double rate) {
  std::size_t at = from;
  for (const auto& [end, due] : log.schedule) {
    if (end <= at) continue;
    const std::size_t stop = std::min(end, to);
    const auto wall = anchor_ns + static_cast<std::int64_t>(static_cast<double>(due - log.first_ns) / rate);
    if (const auto d = wall - unix_now_ns(); d > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(d));
    if (!write_all(fd, log.bytes.data() + at, stop - at)) return false;
    at = stop;
    if (at >= to) break;
  }
  return true;
}

// What the listener saw from one vehicle.
struct Heard {
  std::size_t raw = 0, fixes = 0, eph = 0;
  double max_horizontal_sigma_m = 0.0;
  double max_lat_spread_rad = 0.0, max_lon_spread_rad = 0.0;  // against the first fix (a static receiver)
};

Heard heard_from(const ChildProcess& listener, const std::string& vehicle) {
  Heard h;
  double lat0 = 0.0, lon0 = 0.0;
  for (const std::string& l : listener.lines()) {
    const auto f = fields(l);
    if (f.size() < 2 || f[1] != vehicle) continue;
    if (f[0] == "RAW") ++h.raw;
    if (f[0] == "EPH") ++h.eph;
    if (f[0] == "FIX" && f.size() >= 10) {
      ++h.fixes;
      h.max_horizontal_sigma_m = std::max({h.max_horizontal_sigma_m, std::stod(f[6]), std::stod(f[7])});
      if (h.fixes == 1) {
        lat0 = std::stod(f[3]);
        lon0 = std::stod(f[4]);
      }
      h.max_lat_spread_rad = std::max(h.max_lat_spread_rad, std::abs(std::stod(f[3]) - lat0));
      h.max_lon_spread_rad = std::max(h.max_lon_spread_rad, std::abs(std::stod(f[4]) - lon0));
    }
  }
  return h;
}

constexpr double kUbxRate = 60.0;           // data seconds per wall second
constexpr std::size_t kUbxBytes = 900'000;  // the first 5 minutes of the log: 5 s at kUbxRate

TEST_F(GnssSources, UbxOverTcpReconnectsAndPublishesEpochsAndFixes) {
  const auto log = load_ubx(kUbxBytes);
  COOPNAV_REQUIRE_DATA(log, "u-blox F9P log (../shared/data/gnss/instinct_ublox_f9p)");
  const int server = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(server, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(server, 2), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(::getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const std::string port = std::to_string(ntohs(addr.sin_port));
  constexpr int kDomain = 166;
  std::int64_t anchor = 0;
  // 8 s ahead: the listener and the service start, and discover each other, before the log's first
  // byte, and the link is silent for less than the service's 10 s before it gives the link up.
  const std::string clock = shared_clock(log->first_ns, kUbxRate, 8.0, &anchor);
  // A write to a connection the service closed fails (and the test with it) instead of killing the test.
  ::signal(SIGPIPE, SIG_IGN);

  ProcessGroup group;
  auto& listener = group.start(
      {kListener, "--domain", std::to_string(kDomain), "--clock", clock, "--seconds", "60"}, "listener");
  ASSERT_TRUE(listener.wait_for_line("READY", 10s)) << group.report();
  auto& rover =
      group.start({kCoopnav, "gnss", "--vehicle", "rover1", "--domain", std::to_string(kDomain), "--clock",
                   clock, "--source", "tcp:127.0.0.1:" + port, "--format", "ubx", "--status-period", "0.5"},
                  "rover1/gnss");
  // Two connections: the first half of the log, then (after the service reconnects) the rest.
  const std::size_t half = log->bytes.size() / 2;
  bool sent = true;
  for (int connection = 0; connection < 2; ++connection) {
    const int client = ::accept(server, nullptr, nullptr);
    ASSERT_GE(client, 0);
    // The listener hears the service (its status, every 0.5 s) before any epoch is sent: an
    // epoch published before discovery has matched them is lost for the listener.
    if (connection == 0) {
      ASSERT_TRUE(listener.wait_for_line("STATUS rover1 gnss", 30s)) << group.report();
    }
    sent = sent && send_paced(client, *log, connection == 0 ? 0 : half,
                              connection == 0 ? half : log->bytes.size(), anchor, kUbxRate);
    ::close(client);
  }
  ::close(server);
  EXPECT_TRUE(sent);
  ASSERT_TRUE(
      rover.wait_for_line("gnss: status decoder: " + std::to_string(log->bytes.size()) + " bytes", 15s))
      << group.report();
  rover.signal(SIGTERM);
  EXPECT_EQ(rover.wait_exit(10s), 0) << group.report();
  stop_listener(group, listener);

  const auto summary = summary_line(rover);
  ASSERT_TRUE(summary) << rover.output();
  // Every epoch of the log decoded (the frame cut by the reconnection at most lost), none backwards.
  const long long epochs = count_before(*summary, "epochs, ");
  EXPECT_GE(epochs, static_cast<long long>(log->epochs) - 1) << *summary;
  EXPECT_LE(epochs, static_cast<long long>(log->epochs)) << *summary;
  EXPECT_EQ(count_before(*summary, "backwards epochs"), 0) << *summary;
  EXPECT_EQ(count_before(*summary, "connects,"), 2) << *summary;
  EXPECT_GE(count_before(*summary, "disconnects"), 1) << *summary;
  EXPECT_GE(rover.count_lines("gnss: source lost tcp:127.0.0.1:" + port), 1u) << rover.output();
  const Heard h = heard_from(listener, "rover1");
  std::printf(
      "UBX over TCP: %llu epochs in the log, %zu raw epochs and %zu fixes heard (largest horizontal sigma "
      "%.1f m), "
      "%zu ephemerides\n",
      static_cast<unsigned long long>(log->epochs), h.raw, h.fixes, h.max_horizontal_sigma_m, h.eph);
  EXPECT_EQ(h.raw, static_cast<std::size_t>(epochs));
  EXPECT_GT(h.fixes, h.raw / 2);
  EXPECT_GT(h.max_horizontal_sigma_m, 0.0);
  EXPECT_LT(h.max_lat_spread_rad, 1e-5);  // 60 m: one static receiver
  EXPECT_LT(h.max_lon_spread_rad, 1e-5);
  EXPECT_GT(h.eph, 4u);
  EXPECT_GE(listener.count_lines("STATUS rover1 gnss"), 2u);
}

TEST_F(GnssSources, UbxOverPseudoTerminalAsSerialDevice) {
  const auto log = load_ubx(kUbxBytes);
  COOPNAV_REQUIRE_DATA(log, "u-blox F9P log (../shared/data/gnss/instinct_ublox_f9p)");
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  termios tio{};
  ASSERT_EQ(::tcgetattr(master, &tio), 0);
  ::cfmakeraw(&tio);
  ASSERT_EQ(::tcsetattr(master, TCSANOW, &tio), 0);
  constexpr int kDomain = 167;
  std::int64_t anchor = 0;
  // 12 s ahead: the listener and the service start, and discover each other, before the log's first byte.
  const std::string clock = shared_clock(log->first_ns, kUbxRate, 12.0, &anchor);

  ProcessGroup group;
  auto& listener = group.start(
      {kListener, "--domain", std::to_string(kDomain), "--clock", clock, "--seconds", "60"}, "listener");
  ASSERT_TRUE(listener.wait_for_line("READY", 10s)) << group.report();
  auto& rover =
      group.start({kCoopnav, "gnss", "--vehicle", "rover1", "--domain", std::to_string(kDomain), "--clock",
                   clock, "--source", "serial:" + slave + "@460800", "--status-period", "0.5"},
                  "rover1/gnss");
  ASSERT_TRUE(rover.wait_for_line("gnss: source connected to serial:" + slave + "@460800", 10s))
      << group.report();
  ASSERT_TRUE(listener.wait_for_line("STATUS rover1 gnss", 30s)) << group.report();  // matched (see above)
  EXPECT_TRUE(send_paced(master, *log, 0, log->bytes.size(), anchor, kUbxRate));
  ASSERT_TRUE(
      rover.wait_for_line("gnss: status decoder: " + std::to_string(log->bytes.size()) + " bytes", 15s))
      << group.report();
  rover.signal(SIGTERM);
  EXPECT_EQ(rover.wait_exit(10s), 0) << group.report();
  ::close(master);
  stop_listener(group, listener);

  const auto summary = summary_line(rover);
  ASSERT_TRUE(summary) << rover.output();
  EXPECT_EQ(count_before(*summary, "epochs, "), static_cast<long long>(log->epochs)) << *summary;
  EXPECT_EQ(count_before(*summary, "decode errors"), 0) << *summary;
  const Heard h = heard_from(listener, "rover1");
  std::printf("UBX over a pseudo-terminal: %zu raw epochs and %zu fixes heard, %zu ephemerides\n", h.raw,
              h.fixes, h.eph);
  EXPECT_EQ(h.raw, log->epochs);
  EXPECT_GT(h.fixes, h.raw / 2);
  EXPECT_LT(h.max_lat_spread_rad, 1e-5);
  EXPECT_GT(h.eph, 4u);
}

// Garbage between the frames of a receiver log: bursts of random bytes, some starting with a
// frame's sync characters and a bogus length. The replay goes on, the decoder counts.
void expect_corrupt_stream_counted(const std::string& format, const std::filesystem::path& clean,
                                   std::vector<std::string> extra) {
  std::ifstream in(clean, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::mt19937 rng(7);
  std::vector<std::uint8_t> corrupt;
  std::size_t bursts = 0;
  for (std::size_t at = 0; at < bytes.size();) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1500 + rng() % 3000);
    corrupt.insert(corrupt.end(), bytes.begin() + static_cast<long>(at),
                   bytes.begin() + static_cast<long>(at + n));
    at += n;
    if (format == "ubx")
      corrupt.insert(corrupt.end(), {0xB5, 0x62, 0x02, 0x15, 0x10, 0x00});
    else
      corrupt.insert(corrupt.end(), {0xD3, 0x00, 0x13});
    for (int i = 0, k = 5 + static_cast<int>(rng() % 60); i < k; ++i)
      corrupt.push_back(static_cast<std::uint8_t>(rng()));
    ++bursts;
  }
  const std::string path = ::testing::TempDir() + "/corrupt_" + std::to_string(::getpid()) + "." + format;
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(corrupt.data()), static_cast<std::streamsize>(corrupt.size()));
  }
  gnss::ReceiverDecoder reference(format == "ubx" ? gnss::ReceiverFormat::ubx : gnss::ReceiverFormat::rtcm3);
  if (format == "rtcm3") reference.set_approximate_time(gnss::gps_time_from_week_tow(1709, 3.5 * 86400.0));
  reference.feed(bytes);
  ProcessGroup group;
  std::vector<std::string> argv{kCoopnav, "gnss",     "--vehicle",         "corrupt",        "--domain",
                                "168",    "--source", format + ":" + path, "--replay-speed", "0"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  auto& p = group.start(argv, "corrupt/gnss");
  EXPECT_EQ(p.wait_exit(60s), 0) << group.report();
  std::remove(path.c_str());
  const auto summary = summary_line(p);
  ASSERT_TRUE(summary) << p.output();
  std::printf("%s with %zu garbage bursts: %s\n", format.c_str(), bursts, summary->c_str());
  EXPECT_EQ(count_before(*summary, "bytes,"), static_cast<long long>(corrupt.size())) << *summary;
  EXPECT_GT(count_before(*summary, "decode errors"), 0) << *summary;
  // A burst costs the frame it lands in and at most the next (a fake header's length can
  // swallow its sync): the other epochs of the clean log survive.
  const long long epochs = count_before(*summary, "epochs, ");
  const long long clean_epochs = static_cast<long long>(reference.counters().epochs);
  EXPECT_GE(epochs, clean_epochs - 2 * static_cast<long long>(bursts)) << *summary;
  EXPECT_GE(epochs, clean_epochs / 2) << *summary;
  EXPECT_LE(epochs, clean_epochs) << *summary;
  EXPECT_GT(count_before(*summary, "raw epochs published"), 0) << *summary;
}

TEST_F(GnssSources, CorruptUbxStreamIsCountedNotFatal) {
  const auto path = ubx_path();
  COOPNAV_REQUIRE_DATA(path, "u-blox F9P log (../shared/data/gnss/instinct_ublox_f9p)");
  expect_corrupt_stream_counted("ubx", *path, {});
}

TEST_F(GnssSources, CorruptRtcm3StreamIsCountedNotFatal) {
  const auto path =
      coopnav::testing::data_file(coopnav::testing::rtklib_test_data_dir(), "rcvraw/GMSD7_20121014.rtcm3");
  COOPNAV_REQUIRE_DATA(path, "RTKLIB RTCM 3 log (scripts/setup)");
  expect_corrupt_stream_counted("rtcm3", *path, {"--week", "1709"});
}

// ---------------------------------------------------------------- recorded IMU logs

struct ImuRow {
  double f[3], w[3];
};

// The data rows of a *_gpst.csv IMU log by GPS time (ns), as the file has them (sensor frame).
std::map<std::int64_t, ImuRow> read_imu_rows(const std::filesystem::path& path, int week) {
  std::map<std::int64_t, ImuRow> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == 'g') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double tow = 0.0;
    ImuRow r{};
    if (ss >> tow >> r.f[0] >> r.f[1] >> r.f[2] >> r.w[0] >> r.w[1] >> r.w[2])
      rows[gnss::gps_time_from_week_tow(week, tow)] = r;
  }
  return rows;
}

struct HeardImu {
  std::size_t samples = 0, unknown_stamps = 0, backwards = 0;
  double max_error = 0.0;  // against the expected body-frame values
};

// Compares every IMU line of the listener with the row of the same stamp; `to_body` maps a row
// (sensor frame) to the values expected on the bus.
template <class ToBody>
HeardImu heard_imu(const ChildProcess& listener, const std::string& vehicle,
                   const std::map<std::int64_t, ImuRow>& rows, ToBody to_body) {
  HeardImu h;
  long long last = 0;
  for (const std::string& l : listener.lines()) {
    const auto f = fields(l);
    if (f.size() < 10 || f[0] != "IMU" || f[1] != vehicle) continue;
    ++h.samples;
    const long long t = std::stoll(f[2]);
    if (t <= last) ++h.backwards;
    last = t;
    const auto it = rows.find(t);
    if (it == rows.end()) {
      ++h.unknown_stamps;
      continue;
    }
    const ImuRow expected = to_body(it->second);
    for (int i = 0; i < 3; ++i) {
      h.max_error = std::max({h.max_error, std::abs(std::stod(f[3 + i]) - expected.f[i]),
                              std::abs(std::stod(f[6 + i]) - expected.w[i])});
    }
  }
  return h;
}

TEST_F(GnssSources, ImuLogWalkRecordingArrivesIntactOnTheBus) {
  const auto dir = coopnav::testing::shared_data_dir();
  const auto path = coopnav::testing::data_file(dir, "imu_gnss/ublox_icm_walk/imu_1730_gpst.csv");
  COOPNAV_REQUIRE_DATA(path, "walk IMU log (../shared/data/imu_gnss/ublox_icm_walk)");
  const auto rows = read_imu_rows(*path, 2381);
  ASSERT_GT(rows.size(), 19000u);
  constexpr int kDomain = 176;
  constexpr double kRate = 20.0;  // 134 s of data in under 7 s
  // 12 s ahead: the listener and the service are up before the log's first sample (the service
  // skips samples stamped before the run's time; 3 s were too few beside stress-ng).
  const std::string clock = shared_clock(rows.begin()->first, kRate, 12.0);

  ProcessGroup group;
  auto& listener = group.start(
      {kListener, "--domain", std::to_string(kDomain), "--clock", clock, "--seconds", "60", "--print-imu"},
      "listener");
  ASSERT_TRUE(listener.wait_for_line("READY", 10s)) << group.report();
  // The recording's mounting (README): roll 180 deg, yaw -90 deg.
  auto& sensors =
      group.start({kCoopnav, "sensors", "--vehicle", "walker", "--domain", std::to_string(kDomain), "--clock",
                   clock, "--source", "imu-csv:" + path->string(), "--imu-mounting-rpy-deg", "180,0,-90",
                   "--status-period", "0.5"},
                  "walker/sensors");
  EXPECT_EQ(sensors.wait_exit(30s), 0) << group.report();
  stop_listener(group, listener);

  const auto summary = summary_line(sensors);
  ASSERT_TRUE(summary) << sensors.output();
  EXPECT_EQ(count_before(*summary, "imu samples published"), static_cast<long long>(rows.size())) << *summary;
  EXPECT_EQ(count_before(*summary, "rejected"), 0) << *summary;
  // f_b = C f_s with C = Euler_to_CTM(180, 0, -90 deg): (x, y, z)_b = (-y, -x, -z)_s.
  const HeardImu h = heard_imu(listener, "walker", rows, [](const ImuRow& r) {
    return ImuRow{{-r.f[1], -r.f[0], -r.f[2]}, {-r.w[1], -r.w[0], -r.w[2]}};
  });
  std::printf(
      "IMU log replay: %zu samples in the log, %zu heard (%zu unknown stamps, %zu backwards), largest value "
      "error %.3g\n",
      rows.size(), h.samples, h.unknown_stamps, h.backwards, h.max_error);
  // imu is a best-effort stream: allow a few losses on a loaded machine, nothing else.
  EXPECT_GE(h.samples, rows.size() * 99 / 100);
  EXPECT_LE(h.samples, rows.size());
  EXPECT_EQ(h.unknown_stamps, 0u);
  EXPECT_EQ(h.backwards, 0u);
  EXPECT_LT(h.max_error, 1e-9);
  EXPECT_GE(listener.count_lines("STATUS walker sensors"), 2u);
}

TEST_F(GnssSources, ImuLogBadLinesAreCountedAndGoodSamplesPublished) {
  // 400 good samples at 100 Hz, with every kind of bad line between them.
  const std::string path = ::testing::TempDir() + "/imu_bad_" + std::to_string(::getpid()) + ".csv";
  std::map<std::int64_t, ImuRow> rows;
  {
    std::ofstream out(path);
    out << "# GPS week 2300; synthetic\n"
        << "gpst_tow_s,ax_mps2,ay_mps2,az_mps2,gx_radps,gy_radps,gz_radps\n";
    for (int i = 0; i < 400; ++i) {
      const double tow = 100000.0 + 0.01 * i;
      const ImuRow r{{0.01 * i, -0.2, 9.8}, {1e-4 * i, 0.0, -0.01}};
      char line[160];
      std::snprintf(line, sizeof line, "%.2f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", tow, r.f[0], r.f[1], r.f[2],
                    r.w[0], r.w[1], r.w[2]);
      out << line;
      rows[gnss::gps_time_from_week_tow(2300, tow)] = r;
      if (i % 50 == 10) out << "####garbage" << i << ",x\n";                     // comment: not counted
      if (i % 50 == 20) out << "100000.5,1,2\n";                                 // malformed
      if (i % 50 == 30) out << std::fixed << tow + 0.005 << ",0,0,nan,0,0,0\n";  // non-finite
      if (i % 50 == 40) out << "99999.0,0,0,9.8,0,0,0\n";                        // backwards
    }
  }
  constexpr int kDomain = 177;
  const std::string clock = shared_clock(rows.begin()->first, 2.0, 3.0);
  ProcessGroup group;
  auto& listener = group.start(
      {kListener, "--domain", std::to_string(kDomain), "--clock", clock, "--seconds", "60", "--print-imu"},
      "listener");
  ASSERT_TRUE(listener.wait_for_line("READY", 10s)) << group.report();
  auto& sensors = group.start({kCoopnav, "sensors", "--vehicle", "bench", "--domain", std::to_string(kDomain),
                               "--clock", clock, "--source", "imu-csv:" + path},
                              "bench/sensors");
  EXPECT_EQ(sensors.wait_exit(30s), 0) << group.report();
  stop_listener(group, listener);
  std::remove(path.c_str());

  const auto summary = summary_line(sensors);
  ASSERT_TRUE(summary) << sensors.output();
  std::printf("IMU log with bad lines: %s\n", summary->c_str());
  EXPECT_EQ(count_before(*summary, "imu samples published"), 400) << *summary;
  EXPECT_EQ(count_before(*summary, "malformed,"), 8) << *summary;
  EXPECT_EQ(count_before(*summary, "non-finite,"), 8) << *summary;
  EXPECT_EQ(count_before(*summary, "backwards"), 8) << *summary;
  const HeardImu h = heard_imu(listener, "bench", rows, [](const ImuRow& r) { return r; });
  EXPECT_GE(h.samples, 396u);
  EXPECT_EQ(h.unknown_stamps, 0u);
  EXPECT_EQ(h.backwards, 0u);
  EXPECT_LT(h.max_error, 1e-9);
  // A missing file is a clear error, not a crash.
  auto& missing = group.start({kCoopnav, "sensors", "--vehicle", "bench", "--domain", std::to_string(kDomain),
                               "--source", "imu-csv:/nonexistent/imu.csv"},
                              "missing");
  EXPECT_EQ(missing.wait_exit(20s), 2) << group.report();
  EXPECT_NE(missing.output().find("cannot be read"), std::string::npos) << missing.output();
}

}  // namespace
