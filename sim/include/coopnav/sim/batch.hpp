// Batch runs of a scenario: the cooperative filter and the same filter without
// cooperation on identical sensor data, Monte Carlo over seeds on all cores, and
// the paper's error statistics (RMS and maximum from t = rms_from_s).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/services/estimator/core.hpp"
#include "coopnav/services/trajectory.hpp"
#include "coopnav/sim/consistency.hpp"
#include "coopnav/sim/scenario.hpp"

namespace coopnav::gnss {
class NavigationData;
}

namespace coopnav::sim {

// measurement: CDGNSS baselines and camera LOS drawn from truth with the scenario's error
//   models, as the paper's simulator does.
// cdgnss: the baselines come from simulated raw observables of every vehicle through the
//   CDGNSS engine (RTKLIB moving base); the camera LOS stays at measurement level.
// full: cdgnss, and the camera LOS from rendered frames through the detector and tracker
//   (search windows from the baseline and the filter's attitude).
enum class Fidelity { measurement, cdgnss, full };

// The one place a scenario becomes the chief's filter configuration; chief_core_config
// (chief_estimator.hpp) wraps it for the estimator core that the batch runner and the live
// estimator both drive.
estimator::FilterConfig filter_config(const Scenario& s, bool cooperative);
const char* to_string(Fidelity f);

struct ErrorStats {
  Eigen::Vector3d rms = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

// Errors of one filter over one run (estimate minus truth).
struct FilterErrors {
  ErrorStats acc_bias_mps2;
  ErrorStats gyro_bias_radps;
  ErrorStats att_deg;  // heading, pitch, roll
  std::uint64_t cooperative_fused = 0, cooperative_rejected = 0;
  std::uint64_t pseudorange_fused = 0, pseudorange_rejected = 0;
  std::uint64_t magnetometer_fused = 0, magnetometer_rejected = 0;
  std::uint64_t cdgnss_fixed = 0, cdgnss_float = 0, cdgnss_dropped = 0;  // fidelity cdgnss and full
  // Fidelity full: rendered frames, deputies measured / missed, detection error against the
  // rendered truth (RMS px and mean pixel NEES, 2 when consistent) and LOS error (RMS deg, per axis).
  std::uint64_t camera_frames = 0, camera_measured = 0, camera_missed = 0;
  double camera_pixel_rms_px = 0.0, camera_pixel_nees = 0.0, camera_los_rms_deg = 0.0;
  double final_nees = 0.0;  // normalised estimation error squared over the biases and attitude
  std::map<std::string, std::uint64_t> rejected_by_reason;  // "source/reason" -> count
};

// One row of a run's time series: estimate, truth, and the filter's 1-sigma.
struct SeriesRow {
  double t_s = 0.0;
  Eigen::Vector3d acc_bias_est, acc_bias_true, acc_bias_sigma;
  Eigen::Vector3d gyro_bias_est, gyro_bias_true, gyro_bias_sigma;
  Eigen::Vector3d att_err_deg, att_sigma_deg;
};

struct RunResult {
  std::uint64_t seed = 0;
  FilterErrors coop, nocoop;
  std::vector<SeriesRow> coop_series, nocoop_series;
  // NEES of the biases and attitude and the NIS fused since the previous row, at every row.
  std::vector<ConsistencySample> coop_consistency, nocoop_consistency;
  // The filters' and the truth's trajectories at the series rate (TUM and .pos outputs).
  std::vector<services::TrajectorySample> coop_trajectory, nocoop_trajectory, truth_trajectory;
  std::vector<estimator_service::NavOutput> coop_nav;  // RunOptions::record_nav: the core's nav outputs
};

struct RunOptions {
  Fidelity fidelity = Fidelity::measurement;
  double series_rate_hz = 10.0;  // rows of the time series and samples of the statistics
  double duration_s = 0.0;       // > 0 shortens the scenario (tests)
  bool record_nav = false;       // keep the cooperative core's nav outputs (the live == batch test)
};

RunResult run_once(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed,
                   const RunOptions& opt);

struct Aggregate {  // mean and standard deviation over runs
  FilterErrors mean, spread;
  ConsistencySummary consistency;  // ANEES and NIS over the runs, against their 95 % bands
};

struct MonteCarloResult {
  std::vector<RunResult> runs;
  Aggregate coop, nocoop;
  double wall_time_s = 0.0;
};

// Runs seeds s.seed .. s.seed + runs - 1 on `threads` threads (0: all cores).
// `progress(done, total)` is called from worker threads after each run.
MonteCarloResult run_monte_carlo(const Scenario& s, const gnss::NavigationData& nav, int runs,
                                 const RunOptions& opt, int threads = 0,
                                 const std::function<void(int, int)>& progress = {});

}  // namespace coopnav::sim
