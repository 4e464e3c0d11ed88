// What happened to one measurement or IMU sample: fused, or why not, with its NIS;
// and the per-source counters the filter keeps.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace coopnav::estimator {

enum class Source : int {
  imu = 0,
  pseudorange,
  magnetometer,
  cooperative,
  position_velocity,
  zero_velocity,
  non_holonomic,
  count
};

enum class Reason : int {
  none = 0,           // fused
  not_initialized,    // initialize() not called yet
  non_finite_input,   // NaN or Inf in the input
  time_backwards,     // IMU stamp not after the previous one
  absurd_value,       // outside physical limits (config.limits)
  too_old,            // older than the history horizon
  ahead_of_state,     // stamped after the latest IMU sample
  gate_rejected,      // chi-square innovation gate
  bad_geometry,       // degenerate geometry (zero baseline, LOS along the camera's axis 3, ...)
  too_few_rows,       // nothing usable left (e.g. no satellite above the mask)
  disabled,           // source or deputy switched off in the config
  numerical_failure,  // innovation covariance not positive definite, or the update produced NaN
  imu_gap,            // IMU sample accepted after a gap longer than config.max_imu_gap_ns
  count
};

const char* to_string(Source s);
const char* to_string(Reason r);

struct UpdateOutcome {
  bool fused = false;
  Reason reason = Reason::none;
  double nis = 0.0;            // normalized innovation squared of the rows tested
  int rows = 0;                // rows fused (or tested, when rejected by the gate)
  int rows_excluded = 0;       // rows dropped before fusing (e.g. satellites failing their own gate)
  bool delayed = false;        // applied at a past stamp and re-propagated to the present
  bool gate_bypassed = false;  // fused after config.gate_bypass_after_rejections consecutive rejections
};

struct SourceCounters {
  std::uint64_t fused = 0;
  std::array<std::uint64_t, static_cast<int>(Reason::count)> rejected{};  // by reason
  double nis_sum = 0.0;                                                   // over fused measurements
  std::uint64_t nis_rows = 0;
  std::uint64_t delayed = 0;
  std::uint64_t gate_bypassed = 0;
  std::uint64_t consecutive_gate_rejections = 0;

  std::uint64_t rejected_total() const;
  double mean_nis_per_row() const { return nis_rows ? nis_sum / static_cast<double>(nis_rows) : 0.0; }
};

}  // namespace coopnav::estimator
