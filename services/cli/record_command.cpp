// coopnav record: a DDS participant that writes coopnav topics to an MCAP file
// (services/record: the writer and the recorder). Chunks are closed every --chunk-interval
// wall seconds, so a killed recorder loses at most that much; `--recover FILE` writes the
// summary of such a file. A write error (disk full, ...) ends the run with status 1 and the
// system's reason; nothing is dropped silently.
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/services/output_file.hpp"
#include "coopnav/services/record/recorder.hpp"
#include "monitor_setup.hpp"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

using services::log_error, services::log_info, services::printf_string;
using ull = unsigned long long;

struct RecordOptions {
  MonitorOptions base;  // the domain, DDS, clock and scenario options the monitor takes
  std::string out, recover, compression = "zstd";
  std::vector<std::string> topics;
  double chunk_interval_s = 1.0;
  std::size_t chunk_kib = 1024;
};

int run_recover(const std::string& path) {
  const record::McapWriter::Recovered r = record::McapWriter::recover(path);
  if (r.had_summary) {
    log_info("record",
             path + ": complete already (" + std::to_string(r.messages) + " messages), left as it was");
  } else {
    log_info("record",
             printf_string("%s: recovered %llu messages in %llu chunks, dropped the last %llu bytes",
                           path.c_str(), ull(r.messages), ull(r.chunks), ull(r.dropped_bytes)));
  }
  return 0;
}

int run_record(RecordOptions& opt) {
  swarm::install_stop_handlers();
  const MonitorSetup setup = make_monitor_setup(opt.base);
  const std::string self = opt.base.service.vehicle.empty() ? "recorder" : opt.base.service.vehicle;
  bus::Bus bus(swarm::bus_options(opt.base.service, setup.clock, self));
  record::WriterOptions wo;
  wo.compression = opt.compression == "zstd" ? record::Compression::zstd : record::Compression::none;
  wo.chunk_size_bytes = opt.chunk_kib * 1024;
  wo.library = std::string("coopnav ") + COOPNAV_VERSION;
  const std::string asked = opt.out;
  opt.out = services::unused_path(opt.out);  // never truncate an earlier recording
  if (opt.out != asked) log_info("record", asked + " exists: recording to " + opt.out);
  record::McapWriter writer(opt.out, wo);
  for (std::string& t : opt.topics)
    if (t.rfind("coopnav/", 0) != 0) t = "coopnav/" + t;  // "imu" is coopnav/imu
  record::Recorder recorder(bus, writer, {opt.topics});
  const std::int64_t t0_ns = setup.core.t0_gps_ns != 0 ? setup.core.t0_gps_ns : setup.clock.now_gps_ns();
  log_info("record", printf_string("domain %d on %s, clock %s: %zu topics to %s", opt.base.service.domain,
                                   opt.base.service.dds.c_str(), setup.clock.spec().c_str(),
                                   recorder.topics().size(), opt.out.c_str()));
  std::int64_t next_flush_ns = swarm::unix_now_ns();
  while (!swarm::stop_requested()) {
    if (opt.base.until_s > 0.0 &&
        static_cast<double>(setup.clock.now_gps_ns() - t0_ns) * 1e-9 > opt.base.until_s)
      break;
    recorder.poll();
    if (swarm::unix_now_ns() >= next_flush_ns) {
      recorder.flush();  // a kill now loses at most one interval
      next_flush_ns += static_cast<std::int64_t>(opt.chunk_interval_s * 1e9);
    }
    swarm::nap_ms(10);
  }
  recorder.poll();
  recorder.flush();
  writer.close();
  const record::DiskLatency latency = recorder.disk_latency();
  log_info("record",
           printf_string("record-to-disk latency p50 %.0f ms, p99 %.0f ms, max %.0f ms (%llu messages, "
                         "flushed every %g s)",
                         latency.p50_ms, latency.p99_ms, latency.max_ms, ull(latency.messages),
                         opt.chunk_interval_s));
  for (const auto& [topic, n] : recorder.written())
    log_info("record", printf_string("%s %llu", topic.c_str(), ull(n)));
  for (const bus::TopicCounters& c : bus.counters()) {
    if (c.dropped() > 0)
      log_info("record",
               printf_string("%s: the bus dropped %llu samples", c.topic.c_str(), ull(c.dropped())));
  }
  if (recorder.dropped_queue_full() > 0)
    log_error("record", printf_string("%llu samples dropped: the disk did not keep up",
                                      ull(recorder.dropped_queue_full())));
  log_info("record",
           printf_string("wrote %llu messages in %llu chunks, %llu bytes to %s", ull(writer.stats().messages),
                         ull(writer.stats().chunks), ull(writer.stats().file_bytes), opt.out.c_str()));
  return recorder.dropped_queue_full() > 0 ? 1 : 0;
}

}  // namespace

void add_record_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand("record", "write coopnav topics from the domain to an MCAP file");
  swarm::add_service_options(*cmd, opt->base.service, false);
  cmd->get_option("--scenario")->required(false);  // a scenario gives the time origin of --until
  auto* out = cmd->add_option("--out", opt->out, "the MCAP file to write");
  auto* recover =
      cmd->add_option("--recover", opt->recover, "write the summary of a file cut by a kill, and exit")
          ->check(CLI::ExistingFile);
  out->excludes(recover);
  cmd->add_option("--topics", opt->topics, "topics to record (default: all), e.g. imu nav/state")
      ->delimiter(',');
  cmd->add_option("--until", opt->base.until_s,
                  "stop at this time (s since the scenario start, START, or now)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--compression", opt->compression, "zstd or none")->check(CLI::IsMember({"zstd", "none"}));
  cmd->add_option("--chunk-interval", opt->chunk_interval_s, "close a chunk at least this often, wall s")
      ->check(CLI::Range(0.05, 60.0));
  cmd->add_option("--chunk-kib", opt->chunk_kib, "close a chunk at this size")->check(CLI::Range(1, 1 << 20));
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        if (!opt->recover.empty()) return run_recover(opt->recover);
        if (opt->out.empty()) {
          log_error("record", "needs --out FILE.mcap (or --recover FILE)");
          return 2;
        }
        return run_record(*opt);
      } catch (const record::McapError& e) {
        log_error("record", e.what());
        return 1;
      } catch (const std::exception& e) {
        log_error("record", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
