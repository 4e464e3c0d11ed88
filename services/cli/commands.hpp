// Subcommand registration for the coopnav binary.
#pragma once

#include <CLI/App.hpp>
#include <functional>

namespace coopnav::cli {

// The chosen subcommand's action, set during registration, run after parsing.
struct Registry {
  std::function<int()> action;
  int run() const { return action ? action() : 2; }
};

void add_spp_command(CLI::App& app, Registry& registry);
void add_cdgnss_command(CLI::App& app, Registry& registry);
void add_dds_check_command(CLI::App& app, Registry& registry);
void add_sim_command(CLI::App& app, Registry& registry);
void add_paper_command(CLI::App& app, Registry& registry);
void add_sensors_command(CLI::App& app, Registry& registry);
void add_gnss_command(CLI::App& app, Registry& registry);
void add_vision_command(CLI::App& app, Registry& registry);
void add_estimator_command(CLI::App& app, Registry& registry);
void add_evaluate_command(CLI::App& app, Registry& registry);
void add_monitor_command(CLI::App& app, Registry& registry);
void add_launch_command(CLI::App& app, Registry& registry);
void add_record_command(CLI::App& app, Registry& registry);
void add_replay_command(CLI::App& app, Registry& registry);

}  // namespace coopnav::cli
