// coopnav evaluate: the evaluator of a simulated run as its own process (services/evaluate):
// sim/truth and the chief's nav/state scored, and the non-cooperative filter on the chief's own
// inputs beside it. Closes with the summaries that `coopnav sim` prints for the batch run.
#include <cstdio>
#include <exception>
#include <memory>

#include "commands.hpp"
#include "coopnav/services/evaluate/evaluator.hpp"
#include "coopnav/services/log.hpp"
#include "estimator_setup.hpp"

namespace coopnav::cli {
namespace {

int run_evaluate(EstimatorOptions opt) {
  swarm::install_stop_handlers();
  opt.evaluate = true;
  const EstimatorSetup setup = make_estimator_setup(opt);
  bus::Bus bus(swarm::bus_options(opt.service, setup.clock, opt.service.vehicle + "-evaluate"));
  evaluation::Evaluator evaluator(bus, *setup.evaluation);
  services::log_info(
      "evaluate", services::printf_string("%s on %s domain %d, clock %s, %s%s", opt.service.vehicle.c_str(),
                                          opt.service.dds.c_str(), opt.service.domain,
                                          setup.clock.spec().c_str(), setup.description.c_str(),
                                          opt.compare ? ", with the non-cooperative filter" : ""));
  while (!swarm::stop_requested() && setup.clock.now_gps_ns() <= setup.end_gps_ns + 3'000'000'000) {
    evaluator.poll(setup.clock.now_gps_ns());
    for (const std::string& l : evaluator.take_events()) services::log_info("evaluate", l);
    swarm::nap_ms(3);
  }
  evaluator.finish(setup.clock.now_gps_ns());
  for (const std::string& l : evaluator.take_events()) services::log_info("evaluate", l);
  for (const std::string& l : evaluator.summary_lines()) services::log_info("evaluate", l);
  return 0;
}

}  // namespace

void add_evaluate_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<EstimatorOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "a simulated run judged: the chief's nav/state against sim/truth, beside the non-cooperative filter");
  add_estimator_options(*cmd, *opt);
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_evaluate(*opt);
      } catch (const std::exception& e) {
        services::log_error("evaluate", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
