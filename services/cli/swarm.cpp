#include "swarm.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/time.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/sim/data_dir.hpp"

namespace coopnav::cli::swarm {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) { g_stop.store(true); }

std::int64_t parse_int64(const std::string& text, const char* what) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw std::invalid_argument(std::string("--clock: ") + what + " '" + text + "' is not an integer");
  return v;
}

}  // namespace

std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

RunClock RunClock::parse(const std::string& spec, std::int64_t scenario_start_gps_ns) {
  RunClock c;
  if (spec == "system") return c;
  if (spec.rfind("sim", 0) != 0 || (spec.size() > 3 && spec[3] != ':')) {
    throw std::invalid_argument(
        "--clock: expected 'system' or 'sim[:START|scenario[:RATE[:ANCHOR_UNIX_NS]]]', got '" + spec + "'");
  }
  c.simulated_ = true;
  c.start_gps_ns_ = scenario_start_gps_ns;
  c.anchor_unix_ns_ = unix_now_ns();
  std::vector<std::string> parts;
  std::size_t pos = 4;
  while (spec.size() > 3 && pos <= spec.size()) {
    const std::size_t colon = spec.find(':', pos);
    parts.push_back(spec.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos));
    if (colon == std::string::npos) break;
    pos = colon + 1;
  }
  if (parts.size() > 3) throw std::invalid_argument("--clock: too many fields in '" + spec + "'");
  if (!parts.empty() && parts[0] != "scenario" && !parts[0].empty())
    c.start_gps_ns_ = parse_int64(parts[0], "START");
  if (parts.size() > 1) {
    std::size_t used = 0;
    try {
      c.rate_ = std::stod(parts[1], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != parts[1].size() || !std::isfinite(c.rate_) || c.rate_ <= 0.0 || c.rate_ > 1000.0) {
      throw std::invalid_argument("--clock: RATE '" + parts[1] + "' must be a number in (0, 1000]");
    }
  }
  if (parts.size() > 2) c.anchor_unix_ns_ = parse_int64(parts[2], "ANCHOR");
  if (c.start_gps_ns_ <= 0) throw std::invalid_argument("--clock: START must be a positive GPS time in ns");
  return c;
}

std::int64_t RunClock::now_gps_ns() const {
  if (!simulated_) return bus::system_gps_now_ns();
  const double elapsed_ns = static_cast<double>(unix_now_ns() - anchor_unix_ns_) * rate_;
  return start_gps_ns_ + static_cast<std::int64_t>(elapsed_ns);
}

std::string RunClock::spec() const {
  if (!simulated_) return "system";
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", rate_);
  return "sim:" + std::to_string(start_gps_ns_) + ":" + rate + ":" + std::to_string(anchor_unix_ns_);
}

void add_service_options(CLI::App& cmd, ServiceOptions& opt, bool vehicle_required) {
  auto* v =
      cmd.add_option("--vehicle", opt.vehicle, "this vehicle's id (as in the scenario), e.g. chief, deputy1");
  if (vehicle_required) v->required();
  cmd.add_option("--domain", opt.domain, "DDS domain id")->check(CLI::Range(0, 232));
  cmd.add_option("--dds", opt.dds, "DDS vendor: cyclone or fastdds")
      ->check(CLI::IsMember({"cyclone", "fastdds"}));
  cmd.add_option("--dds-config", opt.dds_config, "vendor XML (default: the built-in loopback configuration)");
  cmd.add_option("--scenario,--config", opt.scenario, "scenario YAML the simulated sources draw from")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--clock", opt.clock, "system, or sim[:START_GPS_NS|scenario[:RATE[:ANCHOR_UNIX_NS]]]");
  cmd.add_option("--seed", opt.seed, "noise seed shared by every process of a run (default: the scenario's)");
  cmd.add_option("--duration", opt.duration_s, "simulated seconds to run (default: the scenario's duration)")
      ->check(CLI::Range(0.0, 1e6));
  cmd.add_option("--log-format", opt.log_format,
                 "text (one 'service: message' line per event) or json (JSON lines)")
      ->check(CLI::IsMember({"text", "json"}))
      ->each([](const std::string& v) { services::set_log_format(services::parse_log_format(v)); });
}

double SimContext::now_s() const { return static_cast<double>(clock.now_gps_ns() - t0_gps_ns) * 1e-9; }

std::int64_t SimContext::gps_ns_at(double t_s) const {
  return t0_gps_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}

SimContext load_sim(const ServiceOptions& opt, bool with_streams) {
  SimContext c;
  c.scenario = sim::load_scenario(opt.scenario);
  if (opt.duration_s > 0.0) {  // as the batch runner shortens a run
    c.scenario.duration_s = std::min(c.scenario.duration_s, opt.duration_s);
    c.scenario.rms_from_s = std::min(c.scenario.rms_from_s, 0.2 * c.scenario.duration_s);
  }
  c.seed = opt.seed != 0 ? opt.seed : c.scenario.seed;
  c.t0_gps_ns = gnss::gps_time_from_week_tow(c.scenario.gps_week, c.scenario.start_tow_s);
  c.clock = RunClock::parse(opt.clock, c.t0_gps_ns);
  c.nav = std::make_shared<const gnss::NavigationData>(
      gnss::NavigationData::from_rinex(sim::resolve_nav_file(c.scenario.gnss.nav_file)));
  if (with_streams) c.streams = sim::simulate_chief_sensors(c.scenario, *c.nav, c.seed);
  return c;
}

bus::BusOptions bus_options(const ServiceOptions& opt, const RunClock& clock, const std::string& vehicle) {
  bus::BusOptions b;
  b.vendor = bus::parse_vendor(opt.dds);
  b.domain = opt.domain;
  b.vehicle = vehicle;
  b.config_path = opt.dds_config;
  b.now_gps_ns = [clock] { return clock.now_gps_ns(); };
  // Faster-than-real-time runs: a sample in flight for a wall millisecond is `rate` ms old.
  b.max_future_ns = static_cast<std::int64_t>(2e9 * std::max(1.0, clock.rate()));
  b.report_drops_at_close = true;  // every service's log ends with what its bus rejected
  return b;
}

ReplayClock::ReplayClock(const std::string& clock_spec, bool clock_given, double replay_speed,
                         std::optional<std::int64_t> first_stamp_ns)
    : data_ns_(std::make_shared<std::atomic<std::int64_t>>(first_stamp_ns.value_or(0))) {
  as_fast_ = first_stamp_ns && !clock_given && replay_speed <= 0.0;
  if (clock_given) {
    clock_ = RunClock::parse(clock_spec, first_stamp_ns.value_or(0));
  } else if (first_stamp_ns && !as_fast_) {
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.9g", replay_speed);
    clock_ = RunClock::parse("sim:" + std::to_string(*first_stamp_ns) + ":" + rate, *first_stamp_ns);
  } else {
    clock_ = RunClock::parse("system", 0);
  }
}

bus::BusOptions ReplayClock::bus_options(const ServiceOptions& opt) const {
  bus::BusOptions b = swarm::bus_options(opt, clock_, opt.vehicle);
  if (as_fast_) {
    b.now_gps_ns = [data = data_ns_] { return data->load(); };
    b.max_future_ns = 3600LL * 1'000'000'000;
  }
  return b;
}

std::string ReplayClock::describe() const { return as_fast_ ? "data (as fast as possible)" : clock_.spec(); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() { return g_stop.load(); }

void nap_ms(int ms) {
  for (int i = 0; i < ms && !stop_requested(); i += 5)
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(5, ms - i)));
}

}  // namespace coopnav::cli::swarm
