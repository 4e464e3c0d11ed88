// What a batch run writes: summary.json (machine readable), per-run CSV time series,
// and PNG figures in the paper's layout (biases with truth and 3-sigma bounds,
// attitude errors; cooperative and non-cooperative in one plot).
#pragma once

#include <string>

#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/scenario.hpp"

namespace coopnav::sim {

// Writes DIR/summary.json, DIR/runs/run_<seed>_{coop,nocoop}.csv and DIR/figures/*.png.
// Throws std::runtime_error naming the path when DIR cannot be written.
void write_batch_outputs(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt,
                         const std::string& dir);

// The summary as JSON text (what summary.json holds).
std::string summary_json(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt);

}  // namespace coopnav::sim
