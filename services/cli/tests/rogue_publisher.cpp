// coopnav_rogue: a misbehaving participant for the swarm's bad-input test. On every topic of
// the table, at --rate-hz (wall), within the simulated window [--from, --until), it writes
//   garbage      bytes that are no Protobuf message               -> bus: unparsable
//   wrong_type   a header naming another message type              -> bus: wrong_type
//   mismatched   payload header claims the chief, envelope "rogue" -> bus: inconsistent_envelope
//   future       the chief's id, stamped now + 1 h                 -> bus: from_future
//   past         the chief's id, stamped now - 1 h                 -> bus: too_old (topics with a max age)
//   foreign      well-formed, consistent, from vehicle "rogue"     -> services: wrong vehicle
// on Cyclone DDS, Fast DDS or both, and prints what it sent per kind at exit. Every payload
// is a valid Header as field 1 (every coopnav message starts so), so no message type needs a
// hand-written encoder; baselines and LOS carry a deputy and values so they look real.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "swarm.hpp"

namespace {

using namespace coopnav;

constexpr std::int64_t kHourNs = 3600LL * 1'000'000'000LL;

// One participant claiming `vehicle`, with a raw writer on every topic.
struct Identity {
  std::unique_ptr<bus::Bus> bus;
  std::vector<std::unique_ptr<bus::detail::PublisherCore>> writers;  // topic_table() order
};

Identity make_identity(const cli::swarm::ServiceOptions& opt, const std::string& vendor,
                       const cli::swarm::RunClock& clock, const std::string& vehicle) {
  cli::swarm::ServiceOptions o = opt;
  o.dds = vendor;
  Identity id;
  bus::BusOptions b = cli::swarm::bus_options(o, clock, vehicle);
  b.report_drops_at_close = false;
  id.bus = std::make_unique<bus::Bus>(b);
  for (const auto& spec : bus::topic_table())
    id.writers.push_back(std::make_unique<bus::detail::PublisherCore>(*id.bus, spec.name, spec.message_type));
  return id;
}

// A payload: the topic's message with `header` (and, for baselines and LOS, plausible values).
std::string payload(const bus::TopicSpec& spec, const v1::Header& header) {
  if (spec.name == bus::topic::cdgnss_baseline) {
    v1::CdgnssBaseline b;
    *b.mutable_header() = header;
    b.set_deputy("deputy1");
    b.mutable_r_sd_ned_m()->set_x(100.0);
    for (int i = 0; i < 6; ++i)
      b.mutable_r_sd_cov_ned_m2()->add_upper(i == 0 || i == 3 || i == 5 ? 1e-4 : 0.0);
    b.set_status(v1::FIX_STATUS_FIXED);
    return b.SerializeAsString();
  }
  if (spec.name == bus::topic::vision_los) {
    v1::VisionLos l;
    *l.mutable_header() = header;
    l.set_deputy("deputy1");
    l.set_azimuth_rad(0.5);
    l.set_elevation_rad(0.0);
    for (double c : {1e-6, 0.0, 1e-6}) l.mutable_azel_cov_rad2()->add_upper(c);
    return l.SerializeAsString();
  }
  // Field 1, length-delimited: a Header. Valid for every coopnav message type.
  const std::string h = header.SerializeAsString();
  std::string out;
  out.push_back(static_cast<char>(0x0A));
  std::size_t n = h.size();
  do {
    const auto byte = static_cast<unsigned char>(n & 0x7F);
    n >>= 7;
    out.push_back(static_cast<char>(n ? (byte | 0x80) : byte));
  } while (n);
  return out + h;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"a misbehaving DDS participant for the swarm's bad-input test"};
  cli::swarm::ServiceOptions opt;
  opt.vehicle = "rogue";
  std::string vendors = "both";
  std::string impersonate = "chief";
  double from_s = 0.0, until_s = 1e9, rate_hz = 5.0;
  app.add_option("--domain", opt.domain)->check(CLI::Range(0, 232));
  app.add_option("--dds", vendors)->check(CLI::IsMember({"cyclone", "fastdds", "both"}));
  app.add_option("--scenario", opt.scenario)->required()->check(CLI::ExistingFile);
  app.add_option("--clock", opt.clock);
  app.add_option("--impersonate", impersonate,
                 "the vehicle id the mismatched and time-shifted samples claim");
  app.add_option("--from", from_s, "simulated second to start at");
  app.add_option("--until", until_s, "simulated second to stop at");
  app.add_option("--rate-hz", rate_hz, "bursts per wall second")->check(CLI::Range(0.1, 100.0));
  CLI11_PARSE(app, argc, argv);

  try {
    cli::swarm::install_stop_handlers();
    const cli::swarm::SimContext ctx = cli::swarm::load_sim(opt, false);
    std::vector<std::string> vendor_list = vendors == "both" ? std::vector<std::string>{"cyclone", "fastdds"}
                                                             : std::vector<std::string>{vendors};
    struct Pair {
      Identity rogue, impostor;
    };
    std::vector<Pair> ids;
    for (const auto& v : vendor_list)
      ids.push_back(
          Pair{make_identity(opt, v, ctx.clock, "rogue"), make_identity(opt, v, ctx.clock, impersonate)});
    std::printf("rogue: on %s domain %d as 'rogue' and '%s', t = %.0f..%.0f s\n", vendors.c_str(), opt.domain,
                impersonate.c_str(), from_s, until_s);
    std::fflush(stdout);

    std::mt19937_64 rng(12345);
    std::map<std::string, std::uint64_t> sent;
    std::uint64_t seq = 0;
    const auto table = bus::topic_table();
    const int period_ms = static_cast<int>(1000.0 / rate_hz);
    while (!cli::swarm::stop_requested() && ctx.now_s() < until_s) {
      if (ctx.now_s() < from_s) {
        cli::swarm::nap_ms(20);
        continue;
      }
      const std::int64_t now = ctx.clock.now_gps_ns();
      for (auto& p : ids) {
        for (std::size_t t = 0; t < table.size(); ++t) {
          const bus::TopicSpec& spec = table[t];
          auto write = [&](Identity& id, const char* kind, std::int64_t stamp, const std::string& bytes) {
            if (id.writers[t]->write(spec.subject.empty() ? "" : "deputy1", seq, stamp,
                                     reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                     bytes.size()) == bus::PublishResult::ok)
              ++sent[kind];
          };
          auto header = [&](const std::string& vehicle, std::int64_t stamp, std::string_view type) {
            v1::Header h;
            h.set_schema(v1::SCHEMA_VERSION_1);
            h.set_vehicle(vehicle);
            h.set_t_gps_ns(stamp);
            h.set_seq(++seq);
            h.set_message_type(std::string(type));
            h.set_source("rogue");
            return h;
          };
          // 0xFF: field 31 with wire type 7, which does not exist: never a valid message.
          std::string garbage(1, static_cast<char>(0xFF));
          const std::size_t n = 16 + rng() % 48;
          for (std::size_t i = 0; i < n; ++i) garbage.push_back(static_cast<char>(rng() & 0xFF));
          ++seq;
          write(p.rogue, "garbage", now, garbage);
          const std::string_view other = t == 0 ? table[1].message_type : table[0].message_type;
          auto h = header("rogue", now, other);
          write(p.rogue, "wrong_type", now, payload(spec, h));
          h = header(impersonate, now, spec.message_type);
          write(p.rogue, "mismatched", now, payload(spec, h));
          h = header(impersonate, now + kHourNs, spec.message_type);
          write(p.impostor, "future", now + kHourNs, payload(spec, h));
          h = header(impersonate, now - kHourNs, spec.message_type);
          write(p.impostor, "past", now - kHourNs, payload(spec, h));
          h = header("rogue", now, spec.message_type);
          write(p.rogue, "foreign", now, payload(spec, h));
        }
      }
      cli::swarm::nap_ms(period_ms);
    }
    std::printf("rogue: sent");
    for (const auto& [kind, count] : sent)
      std::printf(" %s %llu", kind.c_str(), static_cast<unsigned long long>(count));
    std::printf("\n");
    std::fflush(stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rogue: %s\n", e.what());
    return 2;
  }
  return 0;
}
