// The chief's cooperative error-state EKF (paper Section 4): strapdown propagation at IMU
// rate, and corrections from GNSS pseudoranges, magnetometer heading, position/velocity,
// zero velocity and the CDGNSS/vision az/el residual of every deputy (eqs. 8-11).
// One Joseph-form update routine with chi-square gating per source; measurements stamped in the
// past (within the history horizon) are applied at their own stamp and the state re-propagated.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "coopnav/estimator/cooperative_model.hpp"
#include "coopnav/estimator/error_state.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/imu_sample.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/estimator/position_velocity_model.hpp"
#include "coopnav/estimator/pseudorange_model.hpp"
#include "coopnav/estimator/update_outcome.hpp"

namespace coopnav::estimator {

struct DeputyStats {
  std::string deputy_id;
  std::uint64_t fused = 0;
  std::uint64_t rejected = 0;
  std::int64_t last_fused_t_gps_ns = 0;
  double last_nis = 0.0;
};

class CooperativeFilter {
 public:
  explicit CooperativeFilter(const FilterConfig& config);
  ~CooperativeFilter();
  CooperativeFilter(const CooperativeFilter&) = delete;
  CooperativeFilter& operator=(const CooperativeFilter&) = delete;
  CooperativeFilter(CooperativeFilter&&) noexcept;
  CooperativeFilter& operator=(CooperativeFilter&&) noexcept;

  // Starts (or restarts) the filter at x0 with a diagonal covariance from the sigmas.
  // Returns false (and stays uninitialized) for a non-finite state or sigmas.
  bool initialize(const NavState& x0, const InitialSigmas& sigmas);
  bool initialized() const;

  // Propagates from the previous stamp to sample.t_gps_ns with the sample held over the interval.
  UpdateOutcome propagate(const ImuSample& sample);
  UpdateOutcome propagate(const ImuIncrement& increment);

  UpdateOutcome update_pseudoranges(std::int64_t t_gps_ns, std::span<const PseudorangeObs> obs);
  UpdateOutcome update_magnetometer_heading(std::int64_t t_gps_ns, double magnetic_heading_rad,
                                            double sigma_rad);
  UpdateOutcome update_cooperative(const CooperativeObs& obs);  // eqs. (8)-(11)
  UpdateOutcome update_position_velocity(const PositionVelocityObs& obs);
  UpdateOutcome update_zero_velocity(std::int64_t t_gps_ns, double sigma_mps);
  // Ground vehicles: zero lateral and vertical body velocity (non_holonomic_model.hpp).
  UpdateOutcome update_non_holonomic(std::int64_t t_gps_ns, double sigma_lateral_mps,
                                     double sigma_vertical_mps);

  const NavState& state() const;
  const ErrorCovariance& covariance() const;  // error_state.hpp layout
  const FilterConfig& config() const;
  // Switch cooperation on or off while running (the same filter with and without deputies).
  void set_use_cooperative(bool on);

  const SourceCounters& counters(Source s) const;
  const std::vector<DeputyStats>& deputies() const;
  // Deputies fused at the latest IMU epoch that received cooperative measurements.
  std::span<const std::string> deputies_used_last_epoch() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::estimator
