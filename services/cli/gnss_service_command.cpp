// coopnav gnss: one vehicle's GNSS receiver on the bus, by the gnss service library
// (services/gnss): the raw publisher (gnss/raw, gnss/ephemeris latched per satellite and message,
// gnss/fix from RTKLIB's SPP, vehicle/status subject "gnss") and, on the chief with --cdgnss, its
// CDGNSS (every other vehicle's gnss/raw -> cdgnss/baseline per deputy, deputies discovered from
// their data, an engine each until --engine-timeout without epochs). The receiver is the
// scenario's simulated one (--source sim, gnss_sim_source.cpp) or a real one: --source
// ubx:FILE|rtcm3:FILE|rinex:OBS[,NAV]|serial:DEV[@BAUD]|tcp:HOST:PORT (receiver_source.hpp,
// docs/deploy.md); recordings replay at their own pacing on the run clock (--replay-speed), live
// links reconnect with backoff, corrupt bytes are counted, never fatal. With a real receiver the
// chief's engine takes the deputies' gnss/ephemeris too.
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/services/log.hpp"
#include "gnss_setup.hpp"

namespace coopnav::cli {
namespace {

int run_gnss(const GnssOptions& go) {
  swarm::install_stop_handlers();
  GnssSetup setup = make_gnss_setup(go);
  GnssFeed& feed = *setup.feed;
  bus::Bus bus(setup.bus);
  std::unique_ptr<ChiefCdgnss> chief;
  if (setup.chief) chief = std::make_unique<ChiefCdgnss>(bus, go, *setup.nav, *setup.chief);
  setup.node.status_messages = [&feed, &chief] {
    std::vector<std::string> m = feed.status_messages();
    if (chief) m.push_back(chief->status_line());
    return m;
  };
  gnss_service::RawPublisherCore core(*setup.nav, setup.core);
  gnss_service::RawPublisherNode node(bus, core, setup.node);
  services::log_info("gnss", setup.started);
  feed.start(bus, core);
  node.poll(feed.now_gps_ns());
  for (const std::string& line : feed.started_lines(node)) services::log_info("gnss", line);

  auto status = [&](std::int64_t now, bool stopping) {  // a real receiver's, with a log line
    node.publish_status(now, stopping);
    const std::vector<std::string> m = feed.status_messages();
    if (setup.status_period_ns > 0 && !m.empty())
      services::log_info("gnss", "status " + m.back() + "; " + node.status_line());
  };
  std::optional<std::int64_t> ended_unix_ns;
  std::int64_t next_status_ns = swarm::unix_now_ns();
  while (!swarm::stop_requested()) {
    if (!ended_unix_ns && !feed.pump(core)) ended_unix_ns = swarm::unix_now_ns();
    if (ended_unix_ns && swarm::unix_now_ns() - *ended_unix_ns >= setup.linger_ns) break;
    const std::int64_t now = feed.now_gps_ns();
    const gnss_service::RawPublisherOutput& out = node.poll(now);
    if (go.trace)
      for (const auto& e : out.raw) print_trace("raw", go.service.vehicle, e.t_gps_ns);
    if (chief) {
      chief->own(out);
      chief->step(now);
    }
    feed.after_poll(now);
    if (setup.status_period_ns > 0 && swarm::unix_now_ns() >= next_status_ns) {
      status(now, false);
      next_status_ns = swarm::unix_now_ns() + setup.status_period_ns;
    }
    if (go.trace) std::fflush(stdout);
    if (ended_unix_ns)
      swarm::nap_ms(5);
    else
      feed.idle();
  }
  const std::int64_t now = feed.now_gps_ns();
  status(now, true);
  services::log_info("gnss", feed.summary(node, core, chief.get()));
  if (chief) chief->print_summary(now);
  return 0;
}

}  // namespace

void add_gnss_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<GnssOptions>();
  CLI::App* cmd = app.add_subcommand("gnss",
                                     "a vehicle's GNSS receiver (simulated, recorded or live) -> gnss/raw, "
                                     "gnss/ephemeris, gnss/fix; --cdgnss: cdgnss/baseline");
  swarm::add_service_options(*cmd, opt->service);
  cmd->get_option("--scenario")->required(false);
  cmd->add_option(
      "--source", opt->source,
      "sim (the scenario), ubx:FILE, rtcm3:FILE, rinex:OBS[,NAV...], serial:DEVICE[@BAUD] or tcp:HOST:PORT");
  cmd->add_option("--format", opt->format, "byte format of serial and tcp sources")
      ->check(CLI::IsMember({"ubx", "rtcm3"}));
  cmd->add_option(
         "--replay-speed", opt->replay_speed,
         "recorded sources: data seconds per wall second (default 1, real time); 0: as fast as possible")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--week", opt->week,
                  "RTCM 3 logs: GPS week of the recording (RTCM 3 carries only the time of week)")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--systems", opt->systems,
                  "real receivers: constellations for SPP and CDGNSS (G E R C J), default GE");
  cmd->add_option(
      "--nav", opt->assist_nav,
      "real receivers: RINEX navigation file(s), comma-separated, known before the first epoch (an assisted "
      "start: SPP and gnss/ephemeris have every satellite at once)");
  cmd->add_option("--frequencies", opt->frequencies, "real receivers: CDGNSS on L1 (1) or L1 + L2 (2)")
      ->check(CLI::Range(1, 2));
  cmd->add_option(
         "--status-period", opt->status_period_s,
         "seconds between vehicle/status reports (a real receiver's on the wall clock, with a log line)")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->add_flag(
      "--cdgnss", opt->cdgnss,
      "chief: run the CDGNSS engine on every deputy's gnss/raw and publish cdgnss/baseline per deputy");
  cmd->add_option(
         "--baseline", opt->baseline,
         "engine (RTKLIB on the raw observables) or measurement (the scenario's measurement-level baselines)")
      ->check(CLI::IsMember({"engine", "measurement"}));
  cmd->add_option("--pairing-wait", opt->pairing_wait_s,
                  "measurement level: simulated seconds to wait for a deputy epoch")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--engine-timeout", opt->engine_timeout_s,
                  "drop a deputy's engine after this many silent seconds of the run clock (default 2 "
                  "simulated, 10 with a real receiver)")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->add_option("--max-deputies", opt->max_deputies,
                  "engines at most (further vehicles are counted and ignored)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--trace", opt->trace,
                "print 'trace raw|baseline ID EPOCH_MS WALL_NS' per epoch (latency benchmark)");
  cmd->callback([&registry, opt, cmd] {
    opt->clock_given = cmd->count("--clock") > 0;
    opt->replay_speed_given = cmd->count("--replay-speed") > 0;
    opt->engine_timeout_given = cmd->count("--engine-timeout") > 0;
    registry.action = [opt] {
      try {
        if (opt->source != "sim" && !opt->engine_timeout_given) opt->engine_timeout_s = 10.0;
        return run_gnss(*opt);
      } catch (const std::exception& e) {
        services::log_error("gnss", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
