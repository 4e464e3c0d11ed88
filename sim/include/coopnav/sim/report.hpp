// What a batch run writes: summary.json (machine readable, through nlohmann-json; schema in
// docs/sim.md), per-run CSV time series (scripts/plot draws the figures from them) and the first
// run's trajectories for evo (TUM) and rtkplot (RTKLIB .pos).
#pragma once

#include <string>

#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/scenario.hpp"

namespace coopnav::sim {

// Writes DIR/summary.json, DIR/runs/run_<seed>_{coop,nocoop}.csv, and for the first run
// DIR/runs/run_<seed>_{coop,nocoop,truth}.tum and run_<seed>_{coop,nocoop}.pos.
// Throws std::runtime_error naming the path when DIR cannot be written.
void write_batch_outputs(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt,
                         const std::string& dir);

// The summary as JSON text (what summary.json holds).
std::string summary_json(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt);

}  // namespace coopnav::sim
