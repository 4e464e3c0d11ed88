// A real vehicle end to end over the bus, every service its own process: the walk recording
// (../shared/data/imu_gnss/ublox_icm_walk: u-blox UBX at 4 Hz, ICM-45686 IMU at ~152 Hz) replayed
// by `coopnav gnss --source ubx:` and `coopnav sensors --source imu-csv:` into `coopnav estimator
// --vehicle-config deploy/vehicles/ublox-icm-walk.yaml --align sensors`: ephemerides and the
// ionosphere from gnss/ephemeris, levelling from the static start, heading from the course once
// walking, tight coupling of the receiver's own pseudoranges. The estimator's --trajectory is
// scored against the receiver's RTK solution (NAV-PVT, cm when fixed), which no service sees.
// And a vehicle file that does not parse: refused before anything joins the bus.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/testing/data.hpp"
#include "coopnav/testing/processes.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ProcessGroup;
namespace gnss = coopnav::gnss;
namespace core = coopnav::core;

const std::string kCoopnav = COOPNAV_EXE;
const std::string kSource = COOPNAV_SOURCE_DIR;
constexpr int kWeek = 2381;

class RealVehicle : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!coopnav::testing::enter_private_network_namespace(&why))
      std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  }
};

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string item; std::getline(ss, item, sep);) f.push_back(item);
  return f;
}

struct Position {
  double lat_deg = 0, lon_deg = 0, h_m = 0;
};

// NAV-PVT: iTOW (col 0), lon (13), lat (14), ellipsoidal height (15); keyed by ms of GPS time.
std::map<std::int64_t, Position> read_rtk(const std::filesystem::path& path) {
  std::map<std::int64_t, Position> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == 'i') continue;
    const auto f = split(line, ',');
    if (f.size() < 16) continue;
    const std::int64_t t = gnss::gps_time_from_week_tow(kWeek, std::stod(f[0]));
    out[(t + 500'000) / 1'000'000] = {std::stod(f[14]), std::stod(f[13]), std::stod(f[15])};
  }
  return out;
}

struct TrajectoryRow {
  std::int64_t t_gps_ns = 0;
  std::string mode;
  Position p;
  double sigma_n_m = 0, sigma_e_m = 0;
};

std::vector<TrajectoryRow> read_trajectory(const std::filesystem::path& path) {
  std::vector<TrajectoryRow> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    if (f.size() < 15) continue;
    out.push_back({std::stoll(f[0]),
                   f[1],
                   {std::stod(f[2]), std::stod(f[3]), std::stod(f[4])},
                   std::stod(f[11]),
                   std::stod(f[12])});
  }
  return out;
}

// "sim:START:RATE:ANCHOR": the clock every process of the replay shares, starting lead_s from now.
std::string shared_clock(std::int64_t start_gps_ns, double rate, double lead_s) {
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count();
  char r[32];
  std::snprintf(r, sizeof r, "%g", rate);
  return "sim:" + std::to_string(start_gps_ns) + ":" + r + ":" +
         std::to_string(now_ns + static_cast<std::int64_t>(lead_s * 1e9));
}

// The integer after `key` in `line`, -1 when absent.
long long number_after(const std::string& line, const std::string& key) {
  const auto p = line.find(key);
  return p == std::string::npos ? -1 : std::stoll(line.substr(p + key.size()));
}

double first_imu_tow_s(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line[0] != 'g') return std::stod(split(line, ',')[0]);
  return 0.0;
}

TEST_F(RealVehicle, WalkRecordingThroughTheBusAgainstRtk) {
  const auto dir =
      coopnav::testing::data_file(coopnav::testing::shared_data_dir(), "imu_gnss/ublox_icm_walk");
  COOPNAV_REQUIRE_DATA(dir, "walk recording (../shared/data/imu_gnss/ublox_icm_walk)");
  const auto rtk = read_rtk(*dir / "gnss_1730_navpvt.csv");
  ASSERT_GT(rtk.size(), 500u);
  const double t0_tow_s = first_imu_tow_s(*dir / "imu_1730_gpst.csv");
  ASSERT_GT(t0_tow_s, 408000.0);
  constexpr double kRate = 8.0;  // 134 s of data in 17 s
  // The clock starts 12 s from now: the walker stands still only in the recording's first seconds,
  // and the sensors service skips what is past when it starts, so every process must be up and
  // discovered before then, on a loaded machine too (4 s were not enough beside stress-ng).
  const std::string clock = shared_clock(gnss::gps_time_from_week_tow(kWeek, t0_tow_s - 1.5), kRate, 12.0);
  const std::string domain = "179";
  const auto trajectory = std::filesystem::temp_directory_path() / "coopnav_walk_trajectory.csv";
  std::filesystem::remove(trajectory);

  // An assisted start, as a receiver with A-GNSS or a daily broadcast file has it: the log's own
  // ephemerides written as RINEX by RTKLIB's convbin (GPS LNAV of 4 satellites, BeiDou D1/D2),
  // known from the first epoch. Decoded live they complete 8-22 s in, after the static start.
  const auto work = std::filesystem::temp_directory_path() / "coopnav_walk_nav";
  std::filesystem::remove_all(work);
  std::filesystem::create_directories(work);
  const std::string convbin = "convbin -r ubx -n " + (work / "walk.nav").string() + " -d " + work.string() +
                              " " + (*dir / "gnss_1730.ubx").string() + " >/dev/null 2>&1";
  if (std::system("command -v convbin >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "RTKLIB's convbin not installed (apt-get install rtklib)";
  ASSERT_EQ(std::system(convbin.c_str()), 0) << convbin;
  ASSERT_TRUE(std::filesystem::exists(work / "walk.nav"));

  ProcessGroup group;
  auto& estimator = group.start({kCoopnav,
                                 "estimator",
                                 "--vehicle",
                                 "walker",
                                 "--domain",
                                 domain,
                                 "--clock",
                                 clock,
                                 "--vehicle-config",
                                 kSource + "/deploy/vehicles/ublox-icm-walk.yaml",
                                 "--align",
                                 "sensors",
                                 "--align-window",
                                 "6",
                                 "--align-max-spread",
                                 "0.5",
                                 "--rate",
                                 "4",
                                 "--trajectory",
                                 trajectory.string()},
                                "walker/estimator");
  ASSERT_TRUE(estimator.wait_for_line("estimator: walker on", 10s)) << group.report();
  auto& receiver = group.start(
      {kCoopnav, "gnss", "--vehicle", "walker", "--domain", domain, "--clock", clock, "--source",
       "ubx:" + (*dir / "gnss_1730.ubx").string(), "--nav", (work / "walk.nav").string(), "--systems", "GC"},
      "walker/gnss");
  // The recording's IMU mounting (README): roll 180 deg, yaw -90 deg.
  auto& sensors = group.start(
      {kCoopnav, "sensors", "--vehicle", "walker", "--domain", domain, "--clock", clock, "--source",
       "imu-csv:" + (*dir / "imu_1730_gpst.csv").string(), "--imu-mounting-rpy-deg", "180,0,-90"},
      "walker/sensors");
  EXPECT_EQ(sensors.wait_exit(60s), 0) << group.report();
  EXPECT_EQ(receiver.wait_exit(20s), 0) << group.report();
  std::this_thread::sleep_for(1s);  // the last epochs in flight
  estimator.signal(SIGTERM);
  EXPECT_EQ(estimator.wait_exit(20s), 0) << group.report();
  EXPECT_TRUE(estimator.wait_for_line("estimator: aligned at", 1s)) << estimator.output();
  const auto course = estimator.wait_for_line("estimator: heading from the course over ground", 1s);
  ASSERT_TRUE(course) << estimator.output();
  const auto gnss_line = estimator.wait_for_line("estimator: gnss: ", 1s);
  ASSERT_TRUE(gnss_line) << estimator.output();

  // Score the navigating rows against the RTK epoch of the same millisecond.
  const auto rows = read_trajectory(trajectory);
  double sum_h2 = 0, sum_v2 = 0, sum_sigma_h2 = 0;
  int scored = 0, aligning = 0;
  for (const auto& r : rows) {
    if (r.mode != "navigating") {
      ++aligning;
      continue;
    }
    // The RTK solution at the row's stamp, between its 4 Hz epochs (walking: centimetres).
    const std::int64_t t_ms = r.t_gps_ns / 1'000'000;
    const auto after = rtk.lower_bound(t_ms);
    if (after == rtk.end() || after == rtk.begin()) continue;
    const auto before = std::prev(after);
    if (after->first - before->first > 300) continue;  // a gap in the reference
    const double w = static_cast<double>(r.t_gps_ns - before->first * 1'000'000) / 1e6 /
                     static_cast<double>(after->first - before->first);
    const Position ref{before->second.lat_deg + w * (after->second.lat_deg - before->second.lat_deg),
                       before->second.lon_deg + w * (after->second.lon_deg - before->second.lon_deg),
                       before->second.h_m + w * (after->second.h_m - before->second.h_m)};
    const double lat = core::deg_to_rad(r.p.lat_deg);
    const double dn = core::deg_to_rad(ref.lat_deg - r.p.lat_deg) * 6.37e6;
    const double de = core::deg_to_rad(ref.lon_deg - r.p.lon_deg) * 6.37e6 * std::cos(lat);
    const double dd = r.p.h_m - ref.h_m;
    sum_h2 += dn * dn + de * de;
    sum_v2 += dd * dd;
    sum_sigma_h2 += r.sigma_n_m * r.sigma_n_m + r.sigma_e_m * r.sigma_e_m;
    ++scored;
  }
  ASSERT_GT(scored, 200) << rows.size() << " trajectory rows\n" << estimator.output();
  const double rms_h = std::sqrt(sum_h2 / scored), rms_v = std::sqrt(sum_v2 / scored);
  const double sigma_h = std::sqrt(sum_sigma_h2 / scored);
  std::printf(
      "walk over the bus: %zu nav/state rows (%d aligning), %d scored against RTK: horizontal RMS %.2f m "
      "(filter's "
      "sigma RMS %.2f m), vertical RMS %.2f m\n%s\n%s\n",
      rows.size(), aligning, scored, rms_h, sigma_h, rms_v, course->c_str(), gnss_line->c_str());
  // The batch tight coupling of the same data (estimator realdata_walk_test): 7.9 m / 4.1 m.
  EXPECT_LT(rms_h, 10.0);
  EXPECT_LT(rms_v, 8.0);
  EXPECT_GE(number_after(*gnss_line, "estimator: gnss: "), 4) << *gnss_line;  // ephemerides from the bus
  EXPECT_GT(number_after(*gnss_line, "pseudorange epochs fused "), 300) << *gnss_line;
}

TEST_F(RealVehicle, MalformedVehicleFileIsRefusedWithTheField) {
  const auto path = std::filesystem::temp_directory_path() / "coopnav_bad_vehicle.yaml";
  std::ofstream(path) << "vehicle: walker\nimu:\n  velocity_random_walk: 1e-3\n";
  ProcessGroup group;
  auto& estimator = group.start({kCoopnav, "estimator", "--vehicle", "walker", "--domain", "179",
                                 "--vehicle-config", path.string(), "--align", "sensors"},
                                "estimator");
  EXPECT_EQ(estimator.wait_exit(10s), 2) << group.report();
  EXPECT_NE(estimator.output().find("imu.velocity_random_walk: unknown field"), std::string::npos)
      << estimator.output();
  auto& truth =
      group.start({kCoopnav, "estimator", "--vehicle", "walker", "--domain", "179", "--vehicle-config",
                   kSource + "/deploy/vehicles/ublox-icm-walk.yaml", "--align", "truth"},
                  "estimator-truth");
  EXPECT_EQ(truth.wait_exit(10s), 2) << group.report();
  EXPECT_NE(truth.output().find("needs --align sensors"), std::string::npos) << truth.output();
  // An assisted start from a navigation file that is not there: refused with the reason.
  const auto ubx = coopnav::testing::data_file(coopnav::testing::shared_data_dir(),
                                               "imu_gnss/ublox_icm_walk/gnss_1730.ubx");
  if (!ubx) GTEST_SKIP() << "the rest needs the walk recording (../shared/data/imu_gnss/ublox_icm_walk)";
  auto& receiver = group.start({kCoopnav, "gnss", "--vehicle", "walker", "--domain", "179", "--source",
                                "ubx:" + ubx->string(), "--nav", "/nonexistent/brdc.nav"},
                               "gnss");
  EXPECT_EQ(receiver.wait_exit(10s), 2) << group.report();
  EXPECT_NE(receiver.output().find("/nonexistent/brdc.nav"), std::string::npos) << receiver.output();
}

}  // namespace
