// coopnav estimator --replay FILE.mcap: the chief's filter rerun on a recording, without DDS.
// The live code path: an EstimatorNode on the in-process bus, fed by a Player that publishes
// the recorded raw data (imu, mag, gnss/raw, cdgnss/baseline, vision/los, ...) from a bus per
// recorded vehicle, on a step clock set to each message's log time. Everything runs on this
// thread in the recording's order, so two replays give bit-identical nav/state; the line
// "replay: ... digest D" (FNV-1a of every nav/state's bytes) and --replay-out show it.
#include <cinttypes>
#include <memory>
#include <optional>
#include <stdexcept>

#include "coopnav/bus/step_clock.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/services/record/player.hpp"
#include "coopnav/services/record/recorder.hpp"
#include "estimator_setup.hpp"

namespace coopnav::cli {
namespace {

using services::log_info, services::log_warning, services::printf_string;
using ull = unsigned long long;

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (const char c : bytes) h = (h ^ static_cast<std::uint8_t>(c)) * 1099511628211ULL;
  return h;
}

}  // namespace

int run_estimator_replay(const EstimatorOptions& opt) {
  const EstimatorSetup setup = make_estimator_setup(opt);
  const std::string& me = opt.service.vehicle;
  auto options = [&](const std::string& vehicle, const bus::StepClock& clock) {
    bus::BusOptions o;
    o.vendor = bus::Vendor::inproc;
    o.domain = opt.service.domain;
    o.vehicle = vehicle;
    o.now_gps_ns = clock.source();
    return o;
  };
  bus::StepClock clock(1);
  bus::Bus bus(options(me, clock));
  estimator_service::EstimatorCore core(setup.core);
  estimator_service::EstimatorNode node(bus, core, {COOPNAV_VERSION, 1.0, true});
  const record::Recording rec = record::load_recording(opt.replay, node.subscribed_topics());
  if (rec.truncated)
    log_warning("estimator", "replay: " + opt.replay + " is cut (" + rec.truncation +
                                 "): its complete chunks are replayed");
  if (rec.messages.empty())
    throw std::runtime_error("replay: " + opt.replay + " holds none of the estimator's inputs");
  clock.set(rec.messages.front().log_ns);

  // --replay-out: the nav/state as this bus carries them, recorded as `coopnav record` would.
  std::unique_ptr<bus::Bus> out_bus;
  std::unique_ptr<record::McapWriter> out;
  std::unique_ptr<record::Recorder> recorder;
  if (!opt.replay_out.empty()) {
    out_bus = std::make_unique<bus::Bus>(options(me + "-replay-out", clock));
    out = std::make_unique<record::McapWriter>(opt.replay_out);
    recorder = std::make_unique<record::Recorder>(
        *out_bus, *out, record::RecorderOptions{{std::string(bus::topic::nav_state)}});
  }
  record::Player player(
      [&](const std::string& vehicle) { return std::make_unique<bus::Bus>(options(vehicle, clock)); });
  log_info("estimator", printf_string("replay: %s, %zu messages, vehicle %s, %s", opt.replay.c_str(),
                                      rec.messages.size(), me.c_str(), setup.description.c_str()));
  std::uint64_t digest = 1469598103934665603ULL, nav = 0;
  auto step = [&] {
    for (const v1::NavState& m : node.poll(clock.now_gps_ns())) {
      digest = fnv1a(digest, m.SerializeAsString());
      ++nav;
    }
    for (const std::string& l : core.take_events()) log_info("estimator", l);
    if (recorder) recorder->poll();
  };
  for (const record::RecordedMessage& m : rec.messages) {
    if (m.log_ns > clock.now_gps_ns()) {
      step();
      clock.set(m.log_ns);
    }
    player.publish(m);
  }
  step();
  if (out) out->close();
  for (const auto& [why, n] : player.refused())
    log_warning("estimator", printf_string("replay: %llu refused: %s", ull(n), why.c_str()));
  for (const auto& [why, n] : rec.skipped)
    log_warning("estimator", printf_string("replay: %llu skipped: %s", ull(n), why.c_str()));
  for (const auto& d : core.filter().deputies())
    log_info("estimator", printf_string("deputy %s fused %llu rejected %llu", d.deputy_id.c_str(),
                                        static_cast<ull>(d.fused), static_cast<ull>(d.rejected)));
  log_info(
      "estimator",
      printf_string("replay: %llu messages in, %llu nav/state out, phase %s, digest %016" PRIx64,
                    ull(player.published()), ull(nav), std::string(to_string(core.phase())).c_str(), digest));
  return nav > 0 ? 0 : 3;
}

}  // namespace coopnav::cli
