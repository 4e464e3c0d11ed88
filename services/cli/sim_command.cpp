// coopnav sim: batch runs of one scenario, cooperative and non-cooperative filters
// side by side, Monte Carlo over seeds on all cores.
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <string>

#include "commands.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/data_dir.hpp"
#include "coopnav/sim/report.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"

namespace coopnav::cli {
namespace {

void print_errors(const char* label, const sim::Aggregate& a) {
  const auto& m = a.mean;
  std::printf(
      "  %-7s acc bias RMS [%.2e %.2e %.2e] m/s^2  gyro bias RMS [%.2e %.2e %.2e] rad/s  att RMS [%.3f %.3f "
      "%.3f] deg\n",
      label, m.acc_bias_mps2.rms.x(), m.acc_bias_mps2.rms.y(), m.acc_bias_mps2.rms.z(),
      m.gyro_bias_radps.rms.x(), m.gyro_bias_radps.rms.y(), m.gyro_bias_radps.rms.z(), m.att_deg.rms.x(),
      m.att_deg.rms.y(), m.att_deg.rms.z());
}

}  // namespace

int run_sim_case(const std::string& scenario_path, int runs, const std::string& fidelity,
                 const std::string& out_dir, double duration_s, int threads, bool quiet) {
  const sim::Scenario s = sim::load_scenario(scenario_path);
  const auto nav = gnss::NavigationData::from_rinex(sim::resolve_nav_file(s.gnss.nav_file));
  sim::RunOptions opt;
  opt.fidelity = fidelity == "cdgnss" ? sim::Fidelity::cdgnss
                 : fidelity == "full" ? sim::Fidelity::full
                                      : sim::Fidelity::measurement;
  opt.duration_s = duration_s;
  std::mutex print_mutex;
  auto progress = [&](int done, int total) {
    if (quiet) return;
    std::lock_guard<std::mutex> lock(print_mutex);
    std::fprintf(stderr, "\rsim: %s: run %d/%d", s.name.c_str(), done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
  const sim::MonteCarloResult mc = sim::run_monte_carlo(s, nav, runs, opt, threads, progress);
  sim::write_batch_outputs(s, mc, opt, out_dir);
  std::printf("sim: %s, %d runs in %.2f s -> %s/summary.json\n", s.name.c_str(), runs, mc.wall_time_s,
              out_dir.c_str());
  print_errors("coop", mc.coop);
  print_errors("nocoop", mc.nocoop);
  std::printf("  consistency coop:   %s\n", sim::describe(mc.coop.consistency).c_str());
  std::printf("  consistency nocoop: %s\n", sim::describe(mc.nocoop.consistency).c_str());
  if (opt.fidelity == sim::Fidelity::full) {
    const sim::FilterErrors& c = mc.coop.mean;
    std::printf(
        "camera: %llu frames, %llu measured, %llu missed; pixel error RMS %.3f px, pixel NEES %.2f, LOS RMS "
        "%.4f deg\n",
        static_cast<unsigned long long>(c.camera_frames), static_cast<unsigned long long>(c.camera_measured),
        static_cast<unsigned long long>(c.camera_missed), c.camera_pixel_rms_px, c.camera_pixel_nees,
        c.camera_los_rms_deg);
  }
  return 0;
}

void add_sim_command(CLI::App& app, Registry& registry) {
  struct Options {
    std::string scenario, fidelity = "measurement", out = "out/sim";
    int runs = 1, threads = 0;
    double duration_s = 0.0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("sim", "batch simulation of a scenario: cooperative vs non-cooperative filter");
  cmd->add_option("--scenario", opt->scenario,
                  "scenario YAML (e.g. sim/scenarios/paper/mu0_dchi70_r100.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--runs", opt->runs, "Monte Carlo runs (seeds seed..seed+N-1)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option(
         "--fidelity", opt->fidelity,
         "measurement (CDGNSS and camera errors drawn from truth) | cdgnss (baselines from simulated raw "
         "observables through the CDGNSS engine) | full (cdgnss, and the camera LOS from rendered frames "
         "through "
         "the detector and tracker)")
      ->check(CLI::IsMember({"measurement", "cdgnss", "full"}));
  cmd->add_option("--out", opt->out,
                  "output folder (summary.json, runs/*.csv, the first run's runs/*.tum and runs/*.pos; "
                  "scripts/plot DIR draws figures/)");
  cmd->add_option("--duration", opt->duration_s, "shorten the scenario to this many seconds")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", opt->threads, "worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  cmd->callback([opt, &registry] {
    registry.action = [opt] {
      try {
        return run_sim_case(opt->scenario, opt->runs, opt->fidelity, opt->out, opt->duration_s, opt->threads,
                            false);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sim: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
