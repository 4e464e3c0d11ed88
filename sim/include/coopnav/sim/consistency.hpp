// Filter consistency over a Monte Carlo (Bar-Shalom, Li, Kirubarajan, "Estimation with
// Applications to Tracking and Navigation", 5.4): the average NEES of a block of n states over
// N runs (ANEES, N * ANEES ~ chi2(N n) when the filter is consistent) and the average NIS per
// measurement row of a source (its sum over M rows ~ chi2(M)), each against its two-sided 95 %
// chi-square band, over time and at the end.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace coopnav::sim {

struct ChiSquareBand {
  double lower = 0.0, upper = 0.0;
  bool contains(double v) const { return v >= lower && v <= upper; }
};

// The 95 % band of (sum of chi-square draws with `total_dof` degrees of freedom) / divisor:
// ANEES of n states over N runs is chi_square_band_95(N * n, N); NIS per row over M rows is
// chi_square_band_95(M, M). Exact quantiles up to 1000 degrees of freedom, Wilson-Hilferty above
// (relative error below 1e-4 there). total_dof < 1: an empty band {0, 0}.
ChiSquareBand chi_square_band_95(std::int64_t total_dof, double divisor);

// e^T P^-1 e (P symmetric positive definite; NaN when it is not).
double nees(const Eigen::VectorXd& e, const Eigen::MatrixXd& P);

// What one run's filter gives at one sample time.
struct ConsistencySample {
  double t_s = 0.0;
  double nees_bias = 0.0;      // 6 states: accelerometer and gyro biases
  double nees_attitude = 0.0;  // 3 states: rho
  // NIS summed over the updates fused since the previous sample, and their rows.
  double nis_cooperative = 0.0, nis_gnss = 0.0;
  int rows_cooperative = 0, rows_gnss = 0;
};

struct AneesSummary {
  int states = 0, runs = 0;
  ChiSquareBand band;
  std::vector<double> t_s, anees;  // every sample time
  double final_anees = 0.0;        // at the last sample
  double mean_anees = 0.0;         // time mean from `from_s`
  double fraction_inside = 0.0;    // of the samples from `from_s` inside the band
};

struct NisSummary {
  std::uint64_t rows = 0;        // fused rows of every run from `from_s`
  double per_row = 0.0;          // NIS sum / rows: 1 when consistent
  ChiSquareBand band;            // for `rows`
  int epochs = 0;                // sample intervals from `from_s` with an update in some run
  double fraction_inside = 0.0;  // of those, with the runs' NIS per row inside that interval's band
};

struct ConsistencySummary {
  double from_s = 0.0;
  AneesSummary bias, attitude;
  NisSummary cooperative, gnss;
};

// `runs[k]` is run k's samples; every run has the same sample times (the batch runner's series),
// a shorter run counts only where it has samples.
ConsistencySummary summarize_consistency(const std::vector<const std::vector<ConsistencySample>*>& runs,
                                         double from_s);

// One line for a console: final and time-mean ANEES with their band and the fraction of time
// inside it, and the NIS per row of each source with its band.
std::string describe(const ConsistencySummary& c);

}  // namespace coopnav::sim
