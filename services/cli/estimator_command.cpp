// coopnav estimator: the chief's cooperative filter on the bus (services/estimator: the core and
// its bus adapter). Options -> configuration (estimator_setup.hpp) -> adapter, polled until the
// run ends or a stop is requested. --evaluate runs the evaluator beside it (a scenario run).
#include <cstdio>
#include <exception>
#include <memory>

#include "commands.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/services/evaluate/evaluator.hpp"
#include "coopnav/services/log.hpp"
#include "estimator_setup.hpp"

namespace coopnav::cli {
namespace {

using estimator_service::EstimatorCore, estimator_service::EstimatorNode;
using services::log_error, services::log_info, services::printf_string;
using ull = unsigned long long;

void print_lines(const char* service, const std::vector<std::string>& lines) {
  for (const std::string& l : lines) log_info(service, l);
}

int run_estimator(const EstimatorOptions& opt) {
  if (!opt.replay.empty()) return run_estimator_replay(opt);
  swarm::install_stop_handlers();
  const EstimatorSetup setup = make_estimator_setup(opt);
  const swarm::RunClock& clock = setup.clock;
  const std::string& me = opt.service.vehicle;
  bus::Bus bus(swarm::bus_options(opt.service, clock, me));
  EstimatorCore core(setup.core);
  EstimatorNode node(bus, core, {COOPNAV_VERSION, 1.0, true});
  // The evaluator is a participant of its own, as `coopnav evaluate` would be.
  std::unique_ptr<bus::Bus> eval_bus;
  std::unique_ptr<evaluation::Evaluator> evaluator;
  if (setup.evaluation) {
    eval_bus = std::make_unique<bus::Bus>(swarm::bus_options(opt.service, clock, me + "-evaluate"));
    evaluator = std::make_unique<evaluation::Evaluator>(*eval_bus, *setup.evaluation);
  }
  TrajectoryOutput trajectory(opt);
  log_info(
      "estimator",
      printf_string("%s on %s domain %d, clock %s, %s, alignment %s", me.c_str(), opt.service.dds.c_str(),
                    opt.service.domain, clock.spec().c_str(), setup.description.c_str(),
                    setup.core.initial_state ? "from the scenario's truth (perturbed)" : "from sensors"));

  std::int64_t t0_ns = setup.t0_gps_ns, end_ns = setup.end_gps_ns, last_progress_ns = clock.now_gps_ns();
  while (!swarm::stop_requested()) {
    const std::int64_t now_ns = clock.now_gps_ns();
    if (end_ns != std::numeric_limits<std::int64_t>::max() && now_ns > end_ns + 3'000'000'000) break;
    trajectory.write(node, node.poll(now_ns));
    if (t0_ns == 0 && core.first_imu_gps_ns() > 0) {  // a live vehicle's run starts at its first sample
      t0_ns = core.first_imu_gps_ns();
      if (opt.service.duration_s > 0.0)
        end_ns = t0_ns + static_cast<std::int64_t>(opt.service.duration_s * 1e9);
    }
    print_lines("estimator", core.take_events());
    for (const auto& [deputy, t_ns] : core.take_fused_cooperative())
      std::printf("trace fused %s %lld %lld\n", deputy.c_str(),
                  static_cast<long long>((t_ns + 500'000) / 1'000'000),
                  static_cast<long long>(swarm::unix_now_ns()));
    if (opt.trace) std::fflush(stdout);
    if (evaluator) {
      evaluator->poll(now_ns);
      print_lines("evaluate", evaluator->take_events());
    }
    if (core.alignment_timed_out()) {
      log_error("estimator", printf_string("alignment from sensors timed out after %.0f s: %s",
                                           opt.alignment.timeout_s, core.waiting_for().c_str()));
      return 3;
    }
    if (now_ns - last_progress_ns > 10'000'000'000) {
      last_progress_ns = now_ns;
      log_info("estimator",
               printf_string("t=%.1f s, %s, %llu nav/state, deputies in filter %zu",
                             static_cast<double>(core.filter().state().t_gps_ns - t0_ns) * 1e-9,
                             std::string(to_string(core.phase())).c_str(), static_cast<ull>(node.published()),
                             core.filter().deputies().size()));
    }
    swarm::nap_ms(opt.trace ? 1 : 3);
  }
  if (!core.aligned() && !setup.core.initial_state) {
    log_error("estimator", "not aligned by the end of the run: " + core.waiting_for());
    return 3;
  }
  const auto& r = core.rejections();
  log_info(
      "estimator",
      printf_string(
          "done: %llu nav/state published, %llu alignments after an IMU gap; rejected before fusing: %llu "
          "wrong vehicle, %llu stale IMU, %llu unpaired cooperative halves, %llu unusable satellites, %llu "
          "invalid "
          "samples",
          static_cast<ull>(node.published()), static_cast<ull>(core.realignments()),
          static_cast<ull>(r.of("estimator.wrong_vehicle")), static_cast<ull>(r.of("estimator.stale_imu")),
          static_cast<ull>(r.of("estimator.unpaired_cooperative")),
          static_cast<ull>(r.of("estimator.unusable_satellite")),
          static_cast<ull>(r.of("estimator.invalid_sample"))));
  if (setup.vehicle_file) {
    const auto& pr = core.filter().counters(estimator::Source::pseudorange);
    log_info(
        "estimator",
        printf_string("gnss: %llu ephemerides and %llu ionosphere sets from gnss/ephemeris (%llu refused); "
                      "satellites without an ephemeris %llu, without a usable signal %llu, unhealthy %llu; "
                      "%llu raw epochs "
                      "refused; pseudorange epochs fused %llu, rejected %llu, mean NIS/row %.2f",
                      static_cast<ull>(core.ephemerides()), static_cast<ull>(core.ionosphere_sets()),
                      static_cast<ull>(r.of("estimator.bad_ephemeris")),
                      static_cast<ull>(r.of("estimator.no_ephemeris")),
                      static_cast<ull>(r.of("estimator.no_usable_signal")),
                      static_cast<ull>(r.of("estimator.unhealthy_satellite")),
                      static_cast<ull>(r.of("estimator.bad_raw_epoch")), static_cast<ull>(pr.fused),
                      static_cast<ull>(pr.rejected_total()), pr.mean_nis_per_row()));
    if (core.phase() == estimator_service::Phase::aligning)
      log_info("estimator", "the heading never came from the course: the vehicle did not move fast enough");
  }
  for (const auto& d : core.filter().deputies())
    log_info("estimator", printf_string("deputy %s fused %llu rejected %llu", d.deputy_id.c_str(),
                                        static_cast<ull>(d.fused), static_cast<ull>(d.rejected)));
  if (evaluator) {
    evaluator->finish(clock.now_gps_ns());
    print_lines("evaluate", evaluator->take_events());
    print_lines("evaluate", evaluator->summary_lines());
  }
  return 0;
}

}  // namespace

void add_estimator_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<EstimatorOptions>();
  CLI::App* cmd = app.add_subcommand(
      "estimator",
      "the chief's cooperative filter: imu, mag, gnss/raw, cdgnss/baseline, vision/los -> nav/state");
  add_estimator_options(*cmd, *opt);
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_estimator(*opt);
      } catch (const std::exception& e) {
        log_error("estimator", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
