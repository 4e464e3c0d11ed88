// Trajectory files read back by what other tools use: RTKLIB's own readsol for .pos (what
// rtkplot reads), a TUM parser as evo's (whitespace columns, '#' comments) checked against the
// states written; appending after a restart; failed writes counted, never fatal.
#include "coopnav/services/trajectory.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/gnss/solution_file.hpp"
#include "coopnav/v1/nav_state.pb.h"

namespace {

using namespace coopnav;
using services::TrajectoryFormat;
using services::TrajectorySample;
namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("coopnav_traj_" + std::to_string(::getpid()) + "_" + name);
  fs::remove(p);
  return p;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A flight north-east over 10 s at 10 Hz, climbing and turning, with a full covariance.
std::vector<TrajectorySample> flight(std::int64_t t0_ns = 1'400'000'000'000'000'000) {
  std::vector<TrajectorySample> out;
  const core::Geodetic start{43.123456789 * core::kDeg_rad, 11.987654321 * core::kDeg_rad, 120.0};
  for (int i = 0; i < 100; ++i) {
    const double t = 0.1 * i;
    TrajectorySample s;
    s.t_gps_ns = t0_ns + static_cast<std::int64_t>(i) * 100'000'000;
    s.position = {start.lat_rad + 1e-6 * t, start.lon_rad + 2e-6 * t, start.height_m + 0.5 * t};
    s.v_ned_mps = {6.4, 8.9, -0.5};
    s.q_nb = Eigen::AngleAxisd(0.3 + 0.05 * t, Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitX());
    Eigen::Matrix3d A;
    A << 2.0, 0.3, -0.1, 0.0, 1.5, 0.2, 0.0, 0.0, 3.0;
    s.P_r_ned_m2 = A * A.transpose() * (1.0 + 0.01 * i);
    s.P_v_ned_m2 = 0.01 * A * A.transpose();
    s.heading_sigma_rad = 0.01;
    out.push_back(s);
  }
  return out;
}

struct TumRow {
  std::int64_t t_ns;
  Eigen::Vector3d r;
  Eigen::Quaterniond q;
};

std::vector<TumRow> read_tum(const fs::path& p) {
  std::vector<TumRow> rows;
  for (const std::string& l : lines_of(p)) {
    if (l.empty() || l[0] == '#') continue;
    std::istringstream in(l);
    std::string t;
    double v[7];
    in >> t;
    for (double& x : v) in >> x;
    EXPECT_TRUE(in && (in >> std::ws).eof()) << "not 8 columns: " << l;
    const auto dot = t.find('.');
    rows.push_back({std::stoll(t.substr(0, dot)) * 1'000'000'000 + std::stoll(t.substr(dot + 1)),
                    {v[0], v[1], v[2]},
                    Eigen::Quaterniond(v[6], v[3], v[4], v[5])});
  }
  return rows;
}

TEST(TrajectoryFormat, ChosenByNameOrExtension) {
  EXPECT_EQ(services::trajectory_format("auto", "a/b.tum"), TrajectoryFormat::tum);
  EXPECT_EQ(services::trajectory_format("", "run.pos"), TrajectoryFormat::pos);
  EXPECT_EQ(services::trajectory_format("auto", "run.csv"), TrajectoryFormat::csv);
  EXPECT_EQ(services::trajectory_format("auto", "run.txt"), TrajectoryFormat::csv);
  EXPECT_EQ(services::trajectory_format("tum", "run.csv"), TrajectoryFormat::tum);
  EXPECT_THROW(services::trajectory_format("kml", "run.kml"), std::invalid_argument);
}

TEST(TrajectoryTum, ParsedBackMatchesTheStates) {
  const fs::path p = fresh("a.tum");
  const auto samples = flight();
  {
    services::TrajectoryOptions o;
    o.format = TrajectoryFormat::tum;
    services::TrajectoryWriter w(p.string(), o);
    for (const auto& s : samples) w.write(s);
  }
  const auto lines = lines_of(p);
  ASSERT_FALSE(lines.empty());
  const auto origin = services::tum_origin_of(lines.front());
  ASSERT_TRUE(origin) << lines.front();
  EXPECT_NEAR(origin->lat_rad, samples.front().position.lat_rad, 1e-11);
  const auto rows = read_tum(p);
  ASSERT_EQ(rows.size(), samples.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectorySample& s = samples[i];
    EXPECT_EQ(rows[i].t_ns, s.t_gps_ns);
    // The position back in geodetic coordinates through the origin's NED frame.
    const core::Geodetic g = core::geodetic_from_ecef(core::ecef_from_ned(rows[i].r, *origin));
    EXPECT_NEAR(g.lat_rad, s.position.lat_rad, 1e-4 / 6.4e6);  // 0.1 mm
    EXPECT_NEAR(g.lon_rad, s.position.lon_rad, 1e-4 / 4.6e6);
    EXPECT_NEAR(g.height_m, s.position.height_m, 1e-4);
    // The attitude back in the local NED frame of the sample: C_nb = C_ne(here) C_en(origin) C_tb.
    EXPECT_NEAR(rows[i].q.norm(), 1.0, 1e-8);
    const Eigen::Matrix3d C_nb = core::C_ne(s.position.lat_rad, s.position.lon_rad) *
                                 core::C_en(origin->lat_rad, origin->lon_rad) * rows[i].q.toRotationMatrix();
    EXPECT_LT((C_nb - s.q_nb.toRotationMatrix()).norm(), 1e-8) << i;
  }
  // 100 m from the origin the two NED frames differ measurably: the rotation is not skipped.
  const Eigen::Matrix3d C_tn = core::C_ne(origin->lat_rad, origin->lon_rad) *
                               core::C_en(samples.back().position.lat_rad, samples.back().position.lon_rad);
  EXPECT_GT((C_tn - Eigen::Matrix3d::Identity()).norm(), 1e-6);
}

TEST(TrajectoryPos, RtklibReadsolReadsWhatWasWritten) {
  const fs::path p = fresh("a.pos");
  auto samples = flight();
  samples[40].mode = services::TrajectoryMode::degraded;
  samples[41].mode = services::TrajectoryMode::failed;  // RTKLIB writes no line for no solution
  {
    services::TrajectoryOptions o;
    o.format = TrajectoryFormat::pos;
    o.program = "coopnav test";
    services::TrajectoryWriter w(p.string(), o);
    for (const auto& s : samples) w.write(s);
  }
  const auto lines = lines_of(p);
  ASSERT_GT(lines.size(), 3u);
  EXPECT_EQ(lines[0], "% program   : coopnav test");
  const auto sol = gnss::read_solution_file(p.string());
  ASSERT_EQ(sol.size(), samples.size() - 1);
  std::size_t j = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    if (s.mode == services::TrajectoryMode::failed) continue;
    const gnss::Solution& r = sol[j++];
    EXPECT_EQ(r.t_gps_ns, s.t_gps_ns);  // ms in the file, the samples are on whole ms
    const core::Geodetic g = core::geodetic_from_ecef(r.r_e_m);
    EXPECT_NEAR(g.lat_rad, s.position.lat_rad, 2e-9 * core::kDeg_rad);  // %14.9f deg
    EXPECT_NEAR(g.lon_rad, s.position.lon_rad, 2e-9 * core::kDeg_rad);
    EXPECT_NEAR(g.height_m, s.position.height_m, 1e-4);
    EXPECT_EQ(r.quality, s.mode == services::TrajectoryMode::degraded ? gnss::SolutionQuality::dead_reckoning
                                                                      : gnss::SolutionQuality::single);
    // Back in NED: the covariance RTKLIB printed as sdn sde sdu sdne sdeu sdun (4 decimals).
    const Eigen::Matrix3d C = core::C_en(s.position.lat_rad, s.position.lon_rad);
    const Eigen::Matrix3d P = C.transpose() * r.P_r_e_m2 * C;
    EXPECT_LT((P - s.P_r_ned_m2).cwiseAbs().maxCoeff(), 2e-3) << i << "\n" << P << "\n" << s.P_r_ned_m2;
    const Eigen::Vector3d v = C.transpose() * r.v_e_mps;
    EXPECT_LT((v - s.v_ned_mps).norm(), 2e-3) << i;
  }
}

TEST(TrajectoryCsv, KeepsItsColumns) {
  const fs::path p = fresh("a.csv");
  const auto samples = flight();
  {
    services::TrajectoryWriter w(p.string(), {});
    w.write(samples[0]);
  }
  const auto lines = lines_of(p);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("t_gps_ns,mode,lat_deg,lon_deg,height_m,vn_mps,ve_mps,vd_mps,heading_deg,", 0),
            0u);
  EXPECT_EQ(
      lines[1].rfind("1400000000000000000,navigating,43.123456789,11.987654321,120.000,6.4000,8.9000,", 0),
      0u)
      << lines[1];
  const double heading = std::stod(lines[1].substr(lines[1].find(",-0.5000,") + 9));
  EXPECT_NEAR(heading, 0.3 / core::kDeg_rad, 1e-4);
}

TEST(TrajectoryFromMessage, CovarianceInNedFromTheErrorState) {
  v1::NavState m;
  m.mutable_header()->set_t_gps_ns(42);
  m.set_mode(v1::NAV_MODE_NAVIGATING);
  m.mutable_position()->set_lat_rad(0.7);
  m.mutable_position()->set_height_m(100.0);
  m.mutable_q_nb()->set_w(1.0);
  auto* c = m.mutable_error_covariance();
  c->set_rows(17);
  c->set_cols(17);
  for (int i = 0; i < 17 * 17; ++i) c->add_values(0.0);
  c->set_values(0, 1e-12);          // dlat^2
  c->set_values(2 * 17 + 2, 4.0);   // dh^2
  c->set_values(8 * 17 + 8, 1e-4);  // heading
  const TrajectorySample s = services::trajectory_sample(m);
  const auto r = core::earth::radii_of_curvature(0.7);
  EXPECT_NEAR(std::sqrt(s.P_r_ned_m2(0, 0)), 1e-6 * (r.meridian_m + 100.0), 1e-9);
  EXPECT_NEAR(s.P_r_ned_m2(2, 2), 4.0, 1e-12);
  EXPECT_NEAR(s.heading_sigma_rad, 0.01, 1e-12);
}

// A restart appends: the header once, the TUM origin kept from the file, a marker line, and
// every record of both runs there (RTKLIB reads both runs of a .pos).
TEST(TrajectoryAppend, RestartContinuesTheFile) {
  const auto samples = flight();
  for (const TrajectoryFormat f : {TrajectoryFormat::tum, TrajectoryFormat::pos, TrajectoryFormat::csv}) {
    const fs::path p = fresh(std::string("restart.") + services::to_string(f));
    services::TrajectoryOptions o;
    o.format = f;
    {
      services::TrajectoryWriter w(p.string(), o);
      for (std::size_t i = 0; i < 50; ++i) w.write(samples[i]);
    }
    {
      services::TrajectoryWriter w(p.string(), o);
      if (f == TrajectoryFormat::tum) {
        ASSERT_TRUE(w.tum_origin());
        EXPECT_NEAR(w.tum_origin()->lon_rad, samples[0].position.lon_rad, 1e-11);
      }
      for (std::size_t i = 50; i < samples.size(); ++i) w.write(samples[i]);
    }
    const auto lines = lines_of(p);
    int headers = 0, markers = 0, records = 0;
    for (const std::string& l : lines) {
      if (l.find("origin_lat_deg=") != std::string::npos || l.find("latitude(deg)") != std::string::npos ||
          l.rfind("t_gps_ns,", 0) == 0)
        ++headers;
      else if (l.find("appended after a restart") != std::string::npos)
        ++markers;
      else if (!l.empty() && l[0] != '%')
        ++records;
    }
    EXPECT_EQ(headers, 1) << services::to_string(f);
    EXPECT_EQ(markers, f == TrajectoryFormat::csv ? 0 : 1) << services::to_string(f);
    EXPECT_EQ(records, 100) << services::to_string(f);
    if (f == TrajectoryFormat::tum) {
      const auto rows = read_tum(p);
      ASSERT_EQ(rows.size(), 100u);
      EXPECT_LT(rows[60].r.norm(), 1000.0);  // the second run in the first run's frame
      EXPECT_EQ(rows[99].t_ns, samples[99].t_gps_ns);
    }
    if (f == TrajectoryFormat::pos) {
      EXPECT_EQ(gnss::read_solution_file(p.string()).size(), 100u);
    }
  }
}

TEST(TrajectoryAppend, RefusesATumFileWithoutOrigin) {
  const fs::path p = fresh("foreign.tum");
  std::ofstream(p) << "1.0 0 0 0 0 0 0 1\n";
  services::TrajectoryOptions o;
  o.format = TrajectoryFormat::tum;
  EXPECT_THROW(services::TrajectoryWriter(p.string(), o), std::runtime_error);
  EXPECT_EQ(lines_of(p).size(), 1u);  // untouched
}

TEST(OutputFile, ALineCutByACrashIsClosedBeforeAppending) {
  const fs::path p = fresh("cut.txt");
  std::ofstream(p) << "whole line\nhalf a li";
  {
    services::OutputFile f(p.string());
    f.write("next\n");
  }
  EXPECT_EQ(lines_of(p), (std::vector<std::string>{"whole line", "half a li", "next"}));
}

TEST(OutputFile, UnusedPathNeverNamesAnExistingFile) {
  const fs::path p = fresh("rec.mcap"), p1 = fresh("rec-1.mcap"), p2 = fresh("rec-2.mcap");
  fs::remove(p1);
  fs::remove(p2);
  EXPECT_EQ(services::unused_path(p.string()), p.string());
  std::ofstream(p) << "x";
  EXPECT_EQ(services::unused_path(p.string()), p1.string());
  std::ofstream(p1) << "x";
  EXPECT_EQ(services::unused_path(p.string()), p2.string());
  fs::remove(p);
  fs::remove(p1);
  // A device is written as named: no file is created beside /dev/full.
  EXPECT_EQ(services::unused_path("/dev/full"), "/dev/full");
}

TEST(OutputFile, DiskFullIsCountedNotFatal) {
  services::OutputFileOptions o;
  o.retry_interval_s = 0.0;  // every write tries again
  o.max_pending_bytes = 100;
  services::OutputFile f("/dev/full", o);
  for (int i = 0; i < 20; ++i) f.write("0123456789012345678\n");  // 20 bytes each
  f.poll();
  EXPECT_TRUE(f.stats().failing);
  EXPECT_EQ(f.stats().last_error, std::strerror(ENOSPC));
  EXPECT_GE(f.stats().write_failures, 20u);
  EXPECT_EQ(f.stats().records, 20u);
  EXPECT_EQ(f.stats().dropped, 15u);  // 5 records wait in the 100 bytes
  EXPECT_EQ(f.stats().pending_bytes, 100u);
  const auto events = f.take_events();
  ASSERT_EQ(events.size(), 1u);  // once per streak, not per attempt
  EXPECT_NE(events[0].find("/dev/full: write failed: No space left on device"), std::string::npos)
      << events[0];
}

// A file size limit: EFBIG (SIGXFSZ ignored), the records wait, and are written once the limit
// is lifted, in order, with no line cut.
TEST(OutputFile, FileSizeLimitThenRecovery) {
  const fs::path p = fresh("limit.txt");
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  services::OutputFileOptions o;
  o.retry_interval_s = 0.0;
  services::OutputFile f(p.string(), o);
  rlimit tiny = old;
  tiny.rlim_cur = 64;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &tiny), 0);
  for (int i = 0; i < 10; ++i) f.write("record " + std::to_string(i) + " of ten......\n");  // 23 bytes
  f.poll();
  const services::OutputFileStats during = f.stats();
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  EXPECT_TRUE(during.failing);
  EXPECT_EQ(during.last_error, std::strerror(EFBIG));
  EXPECT_EQ(during.dropped, 0u);
  f.poll();
  EXPECT_FALSE(f.stats().failing);
  EXPECT_EQ(f.stats().pending_bytes, 0u);
  const auto events = f.take_events();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_NE(events[1].find("writing again after"), std::string::npos) << events[1];
  const auto lines = lines_of(p);
  ASSERT_EQ(lines.size(), 10u);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(lines[static_cast<std::size_t>(i)], "record " + std::to_string(i) + " of ten......");
}

}  // namespace
