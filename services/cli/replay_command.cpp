// coopnav replay FILE.mcap: a recording published on the bus again, from one participant per
// recorded vehicle, each message with its recorded subject and source stamp, at its log time's
// pace (--rate R times faster) or back to back (--step). The buses' clock is the recording's:
// sim:FIRST_LOG_TIME:RATE, anchored when the first message goes out; the first log line prints
// it, and services that consume the replay take it as their --clock.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/services/record/player.hpp"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

using services::log_error, services::log_info, services::log_warning, services::printf_string;
using ull = unsigned long long;

struct ReplayOptions {
  swarm::ServiceOptions service;
  std::string file;
  std::vector<std::string> topics;
  double rate = 1.0;
  bool step = false;
  double lead_s = 2.0;
};

int run_replay(ReplayOptions& opt) {
  swarm::install_stop_handlers();
  for (std::string& t : opt.topics)
    if (t.rfind("coopnav/", 0) != 0) t = "coopnav/" + t;
  const record::Recording rec = record::load_recording(opt.file, opt.topics);
  if (rec.truncated)
    log_warning("replay", opt.file + " is cut (" + rec.truncation + "): its complete chunks are replayed");
  if (rec.messages.empty()) throw std::runtime_error(opt.file + ": no message to replay");
  const std::int64_t first_ns = rec.messages.front().log_ns;
  // --step: the buses' time is the log time of the message going out.
  auto data_ns = std::make_shared<std::atomic<std::int64_t>>(first_ns);
  const std::int64_t anchor_ns = swarm::unix_now_ns() + static_cast<std::int64_t>(opt.lead_s * 1e9);
  const swarm::RunClock clock = swarm::RunClock::parse(
      "sim:" + std::to_string(first_ns) + ":" + std::to_string(opt.rate) + ":" + std::to_string(anchor_ns),
      0);
  record::Player player([&](const std::string& vehicle) {
    bus::BusOptions o = swarm::bus_options(opt.service, clock, vehicle);
    if (opt.step) o.now_gps_ns = [data_ns] { return data_ns->load(); };
    return std::make_unique<bus::Bus>(o);
  });
  std::set<std::pair<std::string, std::size_t>> endpoints;  // discovery runs during the lead
  for (const record::RecordedMessage& m : rec.messages)
    if (endpoints.emplace(m.vehicle, m.topic).second) player.prepare(m);
  log_info("replay", printf_string("%s: %zu messages, %zu vehicles, %.1f s, on domain %d (%s); clock %s",
                                   opt.file.c_str(), rec.messages.size(), player.buses().size(),
                                   static_cast<double>(rec.messages.back().log_ns - first_ns) * 1e-9,
                                   opt.service.domain, opt.service.dds.c_str(),
                                   opt.step ? "of the messages (--step)" : clock.spec().c_str()));
  while (!swarm::stop_requested() && swarm::unix_now_ns() < anchor_ns) swarm::nap_ms(10);
  std::size_t sent = 0;
  for (const record::RecordedMessage& m : rec.messages) {
    if (swarm::stop_requested()) break;
    if (opt.step) {
      data_ns->store(m.log_ns);
    } else {
      while (!swarm::stop_requested() && clock.now_gps_ns() < m.log_ns) {
        const double wait_ms = static_cast<double>(m.log_ns - clock.now_gps_ns()) * 1e-6 / opt.rate;
        swarm::nap_ms(static_cast<int>(std::min(20.0, std::max(1.0, wait_ms))));
      }
    }
    player.publish(m);
    ++sent;
  }
  for (const auto& [why, n] : player.refused())
    log_warning("replay", printf_string("%llu refused: %s", ull(n), why.c_str()));
  for (const auto& [why, n] : rec.skipped)
    log_warning("replay", printf_string("%llu skipped: %s", ull(n), why.c_str()));
  log_info("replay", printf_string("done: %llu of %zu messages published", ull(player.published()),
                                   rec.messages.size()));
  return sent == rec.messages.size() && player.refused().empty() ? 0 : 1;
}

}  // namespace

void add_replay_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand("replay", "publish an MCAP recording on the bus with its timing");
  cmd->add_option("file", opt->file, "the MCAP recording")->required()->check(CLI::ExistingFile);
  cmd->add_option("--domain", opt->service.domain, "DDS domain id")->check(CLI::Range(0, 232));
  cmd->add_option("--dds", opt->service.dds, "DDS vendor: cyclone or fastdds")
      ->check(CLI::IsMember({"cyclone", "fastdds"}));
  cmd->add_option("--dds-config", opt->service.dds_config,
                  "vendor XML (default: the built-in loopback configuration)");
  cmd->add_option("--topics", opt->topics, "topics to replay (default: all), e.g. imu,nav/state")
      ->delimiter(',');
  auto* rate =
      cmd->add_option("--rate", opt->rate, "times faster than recorded")->check(CLI::Range(0.01, 1000.0));
  cmd->add_flag("--step", opt->step, "no pacing: every message right after the previous one")->excludes(rate);
  cmd->add_option("--lead", opt->lead_s, "wall seconds for discovery before the first message")
      ->check(CLI::Range(0.0, 60.0));
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_replay(*opt);
      } catch (const std::exception& e) {
        log_error("replay", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
