// coopnav_source_listener: a plain subscriber for the source tests (receivers, IMU logs).
// Prints one line per sample it receives on the GNSS topics and vehicle/status, and (with
// --print-imu) on imu, with the values the tests compare:
//   READY
//   RAW VEHICLE T_GPS_NS SATELLITES
//   FIX VEHICLE T_GPS_NS LAT_RAD LON_RAD H_M SIGMA_N_M SIGMA_E_M SIGMA_D_M SATELLITES
//   EPH VEHICLE KEY
//   BASELINE DEPUTY T_GPS_NS N_M E_M D_M STATUS SATELLITES
//   STATUS VEHICLE SERVICE STATE | MESSAGE | MESSAGE ...
//   REASONS VEHICLE SERVICE ID=COUNT ...           (after a STATUS with counted reasons)
//   NAV VEHICLE T_GPS_NS UNIX_NS                   (with --print-nav: nav/state and when it arrived)
//   IMU VEHICLE T_GPS_NS FX FY FZ WX WY WZ COUNTER   (m/s^2, rad/s, body frame)
//   DONE raw N fix N eph N baseline N status N imu N
// until --seconds of wall time pass or SIGINT/SIGTERM.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>

#include "coopnav/bus/subscription.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "swarm.hpp"

namespace {

using namespace coopnav;

double sigma(const v1::Covariance3& c, int i) {  // upper triangle: xx xy xz yy yz zz
  static const int diag[3] = {0, 3, 5};
  return c.upper_size() == 6 ? std::sqrt(std::max(0.0, c.upper(diag[i]))) : -1.0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("coopnav_source_listener: prints what arrives on the GNSS topics");
  cli::swarm::ServiceOptions opt;
  opt.vehicle = "listener";
  opt.clock = "system";
  double seconds = 30.0;
  bool print_imu = false, print_nav = false;
  app.add_option("--domain", opt.domain, "DDS domain id");
  app.add_option("--dds", opt.dds, "cyclone or fastdds");
  app.add_option("--clock", opt.clock,
                 "system or sim:START_GPS_NS[:RATE[:ANCHOR_UNIX_NS]], as the publishers'");
  app.add_option("--seconds", seconds, "wall seconds to listen");
  app.add_flag("--print-imu", print_imu, "print every imu sample (else they are only counted)");
  app.add_flag("--print-nav", print_nav, "print every nav/state with the wall time it arrived");
  CLI11_PARSE(app, argc, argv);
  cli::swarm::install_stop_handlers();
  const cli::swarm::RunClock clock = cli::swarm::RunClock::parse(opt.clock, 1);
  bus::BusOptions b = cli::swarm::bus_options(opt, clock, opt.vehicle);
  bus::Bus bus(b);
  std::mutex mutex;
  std::uint64_t raws = 0, fixes = 0, ephs = 0, baselines = 0, statuses = 0, imus = 0;
  bus::Subscription<v1::GnssRawEpoch> raw(
      bus, bus::topic::gnss_raw,
      [&](const v1::GnssRawEpoch& m, const bus::SampleMeta& meta) {
        std::lock_guard lock(mutex);
        ++raws;
        std::printf("RAW %s %lld %d\n", std::string(meta.vehicle).c_str(),
                    static_cast<long long>(m.header().t_gps_ns()), m.satellites_size());
      },
      {}, 4096);
  bus::Subscription<v1::GnssFix> fix(
      bus, bus::topic::gnss_fix,
      [&](const v1::GnssFix& m, const bus::SampleMeta& meta) {
        std::lock_guard lock(mutex);
        ++fixes;
        std::printf("FIX %s %lld %.9f %.9f %.3f %.3f %.3f %.3f %u\n", std::string(meta.vehicle).c_str(),
                    static_cast<long long>(m.header().t_gps_ns()), m.position().lat_rad(),
                    m.position().lon_rad(), m.position().height_m(), sigma(m.position_cov_ned_m2(), 0),
                    sigma(m.position_cov_ned_m2(), 1), sigma(m.position_cov_ned_m2(), 2),
                    m.satellites_used());
      },
      {}, 4096);
  bus::Subscription<v1::GnssEphemeris> eph(
      bus, bus::topic::gnss_ephemeris,
      [&](const v1::GnssEphemeris&, const bus::SampleMeta& meta) {
        std::lock_guard lock(mutex);
        ++ephs;
        std::printf("EPH %s %s\n", std::string(meta.vehicle).c_str(), std::string(meta.subject).c_str());
      },
      {}, 4096);
  bus::Subscription<v1::CdgnssBaseline> base(
      bus, bus::topic::cdgnss_baseline,
      [&](const v1::CdgnssBaseline& m, const bus::SampleMeta&) {
        std::lock_guard lock(mutex);
        ++baselines;
        std::printf("BASELINE %s %lld %.6f %.6f %.6f %d %u\n", m.deputy().c_str(),
                    static_cast<long long>(m.header().t_gps_ns()), m.r_sd_ned_m().x(), m.r_sd_ned_m().y(),
                    m.r_sd_ned_m().z(), static_cast<int>(m.status()), m.satellites_used());
      },
      {}, 4096);
  bus::Subscription<v1::VehicleStatus> status(
      bus, bus::topic::vehicle_status,
      [&](const v1::VehicleStatus& m, const bus::SampleMeta& meta) {
        std::lock_guard lock(mutex);
        ++statuses;
        std::string text;
        for (const auto& s : m.messages()) text += " | " + s;
        std::printf("STATUS %s %s %d%s\n", std::string(meta.vehicle).c_str(), m.service().c_str(),
                    static_cast<int>(m.state()), text.c_str());
        std::string reasons;
        for (const auto& r : m.rejections()) reasons += " " + r.reason() + "=" + std::to_string(r.count());
        if (!reasons.empty())
          std::printf("REASONS %s %s%s\n", std::string(meta.vehicle).c_str(), m.service().c_str(),
                      reasons.c_str());
      },
      {}, 4096);
  bus::Subscription<v1::ImuSample> imu(
      bus, bus::topic::imu,
      [&](const v1::ImuSample& m, const bus::SampleMeta& meta) {
        std::lock_guard lock(mutex);
        ++imus;
        if (!print_imu) return;
        const auto& f = m.rates().specific_force_b_mps2();
        const auto& w = m.rates().angular_rate_b_radps();
        std::printf("IMU %s %lld %.9g %.9g %.9g %.9g %.9g %.9g %llu\n", std::string(meta.vehicle).c_str(),
                    static_cast<long long>(m.header().t_gps_ns()), f.x(), f.y(), f.z(), w.x(), w.y(), w.z(),
                    static_cast<unsigned long long>(m.sensor_counter()));
      },
      {}, 16384);
  std::optional<bus::Subscription<v1::NavState>> nav;
  if (print_nav)
    nav.emplace(
        bus, bus::topic::nav_state,
        [&](const v1::NavState& m, const bus::SampleMeta& meta) {
          const auto unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
          std::lock_guard lock(mutex);
          std::printf("NAV %s %lld %lld\n", std::string(meta.vehicle).c_str(),
                      static_cast<long long>(m.header().t_gps_ns()), static_cast<long long>(unix_ns));
        },
        bus::PeerHandler{}, std::size_t{4096});
  std::printf("READY\n");
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!cli::swarm::stop_requested() && std::chrono::steady_clock::now() < end) {
    cli::swarm::nap_ms(50);
    std::lock_guard lock(mutex);
    std::fflush(stdout);
  }
  std::lock_guard lock(mutex);
  std::printf("DONE raw %llu fix %llu eph %llu baseline %llu status %llu imu %llu\n",
              static_cast<unsigned long long>(raws), static_cast<unsigned long long>(fixes),
              static_cast<unsigned long long>(ephs), static_cast<unsigned long long>(baselines),
              static_cast<unsigned long long>(statuses), static_cast<unsigned long long>(imus));
  std::fflush(stdout);
  return 0;
}
