// coopnav: one binary, one subcommand per service or tool. Each subcommand lives
// in its own file and registers itself here.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"coopnav: cooperative CDGNSS/vision navigation for UAV swarms"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("coopnav ") + COOPNAV_VERSION);
  coopnav::cli::Registry registry;
  coopnav::cli::add_spp_command(app, registry);
  coopnav::cli::add_cdgnss_command(app, registry);
  coopnav::cli::add_dds_check_command(app, registry);
  coopnav::cli::add_sim_command(app, registry);
  coopnav::cli::add_paper_command(app, registry);
  coopnav::cli::add_sensors_command(app, registry);
  coopnav::cli::add_gnss_command(app, registry);
  coopnav::cli::add_vision_command(app, registry);
  coopnav::cli::add_estimator_command(app, registry);
  coopnav::cli::add_evaluate_command(app, registry);
  coopnav::cli::add_monitor_command(app, registry);
  coopnav::cli::add_launch_command(app, registry);
  coopnav::cli::add_record_command(app, registry);
  coopnav::cli::add_replay_command(app, registry);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // usage and configuration errors exit with 2
  }
  return registry.run();
}
