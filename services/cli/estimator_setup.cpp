#include "estimator_setup.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/sim/chief_estimator.hpp"
#include "vehicle_config.hpp"

namespace coopnav::cli {

void add_estimator_options(CLI::App& cmd, EstimatorOptions& opt) {
  swarm::add_service_options(cmd, opt.service);
  cmd.get_option("--scenario")->required(false);  // a vehicle file replaces it
  cmd.add_option("--vehicle-config", opt.vehicle_config,
                 "a real vehicle's configuration (deploy/vehicles/*.yaml) instead of a scenario: orbits from "
                 "gnss/ephemeris, measured pseudoranges, alignment from sensors, the system clock unless "
                 "--clock says "
                 "otherwise")
      ->check(CLI::ExistingFile);
  cmd.add_option("--trajectory", opt.trajectory,
                 "append every published nav/state to this file (never truncated; synced every second)");
  cmd.add_option(
         "--trajectory-format", opt.trajectory_format,
         "csv (coopnav's columns), tum (evo: t x y z qx qy qz qw, NED at the first sample), pos (RTKLIB "
         "solution, rtkplot), or auto: by the extension (.tum, .pos, else csv)")
      ->check(CLI::IsMember({"auto", "csv", "tum", "pos"}));
  cmd.add_option("--replay", opt.replay,
                 "rerun the filter on this MCAP recording's raw data, on the in-process bus (no DDS)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--replay-out", opt.replay_out, "with --replay: write the nav/state to this MCAP file");
  cmd.add_option("--rate", opt.rate_hz, "nav/state rate, Hz of sample time")->check(CLI::Range(0.1, 200.0));
  cmd.add_option("--deputy-window", opt.deputy_window_s,
                 "a deputy counts as used when fused within this many seconds")
      ->check(CLI::Range(0.1, 60.0));
  cmd.add_flag("--trace", opt.trace,
               "print 'trace fused ID EPOCH_MS WALL_NS' per fused cooperative epoch (latency benchmark)");
  cmd.add_flag("--evaluate", opt.evaluate,
               "simulation: score the filter against sim/truth and run the non-cooperative filter beside it "
               "(the evaluator, as `coopnav evaluate`), closing with their summaries");
  cmd.add_flag("!--no-compare", opt.compare, "--evaluate without the non-cooperative filter");
  cmd.add_option(
         "--align", opt.align,
         "initial alignment: truth (simulation: the scenario's truth at the first imu sample, perturbed as "
         "the "
         "batch runner does), sensors (the vehicle's own imu, gnss/fix, mag and cooperative pairs), or auto "
         "(truth with --scenario, sensors with --vehicle-config)")
      ->check(CLI::IsMember({"auto", "truth", "sensors"}));
  auto& a = opt.alignment;
  cmd.add_option("--align-window", a.window_s, "sensors: quasi-static imu window, s of sample time")
      ->check(CLI::Range(0.5, 600.0));
  cmd.add_option("--align-timeout", a.timeout_s,
                 "sensors: give up (exit 3) after this many s of run-clock time without an alignment; 0 "
                 "waits for ever")
      ->check(CLI::Range(0.0, 86400.0));
  cmd.add_option("--align-max-accel", a.max_force_error_mps2,
                 "sensors: refuse a window whose mean specific-force norm is further than this from g, m/s^2")
      ->check(CLI::Range(0.001, 5.0));
  cmd.add_option(
         "--align-max-spread", a.max_spread_mps2,
         "sensors: refuse a window whose specific force spreads (RMS about its mean) beyond this, m/s^2")
      ->check(CLI::Range(0.001, 10.0));
  cmd.add_option("--align-max-rate", a.max_rate_deg_s,
                 "sensors: refuse a window whose mean angular rate exceeds this, deg/s")
      ->check(CLI::Range(0.01, 90.0));
  cmd.add_option("--mag-bias-sigma", a.mag_bias_sigma_deg,
                 "sensors: 1-sigma heading bias of the magnetometer (hard/soft iron), deg, added to a "
                 "magnetometer heading")
      ->check(CLI::Range(0.0, 90.0));
  cmd.add_option("--align-speed-sigma", a.speed_sigma_mps,
                 "sensors: velocity sigma when the fix has no velocity (it starts at zero), m/s")
      ->check(CLI::Range(0.01, 100.0));
  cmd.add_option(
         "--align-coop-wait", a.coop_wait_s,
         "sensors: while deputies' baselines arrive, wait this many s of run-clock time for paired LOS (the "
         "cooperative heading) before aligning from the magnetometer")
      ->check(CLI::Range(0.0, 3600.0));
}

namespace {

// A scenario run: the filter as the batch runner configures it, the scenario's orbits, and for
// --align truth the chief's truth at the first IMU sample, perturbed by one draw of the initial
// covariance (sim::perturbed_initial_estimate, as the batch runner starts).
void configure_from_scenario(const EstimatorOptions& opt, const std::string& align, EstimatorSetup& e) {
  auto ctx = std::make_shared<swarm::SimContext>(swarm::load_sim(opt.service, align == "truth"));
  const sim::Scenario& s = ctx->scenario;
  const std::string& me = opt.service.vehicle;
  if (s.chief().id != me)
    throw std::runtime_error("runs on the chief '" + s.chief().id + "', not on '" + me + "'");
  e.clock = ctx->clock;
  e.description = "scenario " + s.source_file;
  // The configuration the batch runner drives the same core with (sim/chief_estimator.hpp).
  sim::ChiefEstimatorInputs in;
  in.nav = ctx->nav;
  in.true_clock_bias_m0 = ctx->streams.true_receiver_clock_bias_m0;
  in.seed = ctx->seed;
  in.truth_initial_state = align == "truth";
  const estimator_service::CoreConfig base = std::move(e.core);
  e.core = sim::chief_core_config(s, in);
  e.core.vehicle = base.vehicle;
  e.core.rate_hz = base.rate_hz;
  e.core.deputy_window_s = base.deputy_window_s;
  e.core.align = base.align;
  e.core.heading = base.heading;
  e.core.record_fused_cooperative = base.record_fused_cooperative;
  e.t0_gps_ns = ctx->t0_gps_ns;
  e.end_gps_ns = ctx->gps_ns_at(s.duration_s);
  if (opt.evaluate) {
    evaluation::EvaluatorConfig ev;
    ev.chief = me;
    ev.rms_from_gps_ns = ctx->gps_ns_at(s.rms_from_s);
    if (opt.compare) ev.nocoop = e.core;  // the same configuration; the evaluator turns cooperation off
    e.evaluation = std::move(ev);
  }
}

void configure_from_vehicle_file(const EstimatorOptions& opt, EstimatorSetup& e) {
  if (!opt.service.scenario.empty())
    throw std::runtime_error("--vehicle-config and --scenario exclude each other");
  if (opt.align == "truth")
    throw std::runtime_error("--vehicle-config needs --align sensors (a real vehicle has no truth)");
  if (opt.evaluate) throw std::runtime_error("--evaluate needs a scenario (sim/truth)");
  const VehicleConfig v = load_vehicle_config(opt.vehicle_config);
  if (v.vehicle != opt.service.vehicle)
    throw std::runtime_error(opt.vehicle_config + " configures '" + v.vehicle + "', not '" +
                             opt.service.vehicle + "'");
  // The scenario's default clock has no meaning here: a real vehicle runs on the system clock.
  const std::string clock = opt.service.clock == "sim:scenario" ? "system" : opt.service.clock;
  if (clock.find("scenario") != std::string::npos)
    throw std::runtime_error("--clock: 'scenario' needs a scenario");
  e.clock = swarm::RunClock::parse(clock, 0);
  e.description = "vehicle file " + opt.vehicle_config + ", orbits from gnss/ephemeris";
  e.vehicle_file = true;
  e.core.filter = v.filter;
  e.core.code = v.code;
  e.core.pseudoranges = estimator_service::PseudorangeSource::code_observables;
  e.core.heading = v.heading;
  e.core.course_allowed = true;
  e.core.course_min_speed_mps = v.course_min_speed_mps;
  e.core.course_heading_sigma_rad = v.course_heading_sigma_rad;
  e.t0_gps_ns = e.clock.simulated() ? e.clock.start_gps_ns() : 0;
  if (opt.service.duration_s > 0.0 && e.t0_gps_ns > 0)
    e.end_gps_ns = e.t0_gps_ns + static_cast<std::int64_t>(opt.service.duration_s * 1e9);
}

}  // namespace

EstimatorSetup make_estimator_setup(const EstimatorOptions& opt) {
  if (opt.service.scenario.empty() && opt.vehicle_config.empty())
    throw std::runtime_error("needs --scenario (simulation) or --vehicle-config (a real vehicle)");
  EstimatorSetup e;
  e.core.vehicle = opt.service.vehicle;
  e.core.rate_hz = opt.rate_hz;
  e.core.deputy_window_s = opt.deputy_window_s;
  e.core.align = opt.alignment;
  e.core.record_fused_cooperative = opt.trace;
  if (opt.vehicle_config.empty())
    configure_from_scenario(opt, opt.align == "sensors" ? "sensors" : "truth", e);
  else
    configure_from_vehicle_file(opt, e);
  e.core.t0_gps_ns = e.t0_gps_ns;
  return e;
}

TrajectoryOutput::TrajectoryOutput(const EstimatorOptions& opt) {
  if (opt.trajectory.empty()) return;
  services::TrajectoryOptions to;
  to.format = services::trajectory_format(opt.trajectory_format, opt.trajectory);
  to.program = "coopnav estimator " COOPNAV_VERSION;
  try {
    writer_ = std::make_unique<services::TrajectoryWriter>(opt.trajectory, to);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("--trajectory: ") + e.what());
  }
  const std::uint64_t had = writer_->file().size_at_open();
  services::log_info("estimator",
                     services::printf_string(
                         "trajectory (%s) to %s%s", services::to_string(to.format), opt.trajectory.c_str(),
                         had > 0 ? (", appended after " + std::to_string(had) + " bytes").c_str() : ""));
}

void TrajectoryOutput::write(estimator_service::EstimatorNode& node,
                             const std::vector<v1::NavState>& published) {
  if (!writer_) return;
  for (const v1::NavState& m : published) writer_->write(services::trajectory_sample(m));
  writer_->poll();
  services::OutputFile& f = writer_->file();
  const auto events = f.take_events();
  for (const std::string& e : events)
    (f.stats().failing ? services::log_error : services::log_info)("estimator", e);
  if (events.empty() && f.stats().write_failures == 0 && f.stats().dropped == 0) return;
  services::ReasonCounts faults;
  faults.add("estimator.trajectory_write_failed", f.stats().write_failures);
  faults.add("estimator.trajectory_dropped", f.stats().dropped);
  const std::string message = f.stats().failing
                                  ? "trajectory " + f.path() + ": " + f.stats().last_error + ", " +
                                        std::to_string(f.stats().pending_bytes) + " bytes waiting"
                                  : "";
  node.set_output_faults(faults, message, f.stats().failing);
}

}  // namespace coopnav::cli
