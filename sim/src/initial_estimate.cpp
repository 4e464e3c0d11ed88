#include "coopnav/sim/initial_estimate.hpp"

#include <cmath>
#include <random>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/error_state.hpp"

namespace coopnav::sim {

estimator::InitialSigmas initial_sigmas(const Scenario& s) {
  using core::kDeg_rad;
  estimator::InitialSigmas sig = estimator::InitialSigmas::from_grade(estimator::to_si(s.imu.grade));
  sig.position_ned_m = Eigen::Vector3d(3.0, 3.0, 5.0);
  sig.velocity_ned_mps = Eigen::Vector3d::Constant(0.1);
  // Levelling gives roll and pitch to a few tenths of a degree; heading comes from the
  // (biased) magnetometer.
  sig.attitude_rad = Eigen::Vector3d(0.3 * kDeg_rad, 0.3 * kDeg_rad, 3.0 * kDeg_rad);
  sig.clock_bias_m = 30.0;
  sig.clock_drift_mps = 1.0;
  return sig;
}

estimator::NavState to_nav_state(const TruthState& x, std::int64_t t_gps_ns) {
  estimator::NavState n;
  n.t_gps_ns = t_gps_ns;
  n.lat_rad = x.lat_rad;
  n.lon_rad = x.lon_rad;
  n.height_m = x.height_m;
  n.v_ned_mps = x.v_ned_mps;
  n.q_nb = x.q_nb;
  return n;
}

estimator::NavState perturbed_initial_estimate(const estimator::NavState& truth_in,
                                               const estimator::InitialSigmas& sig, std::uint64_t seed) {
  namespace ei = estimator::error_index;
  estimator::NavState truth = truth_in;
  truth.accel_bias_b_mps2.setZero();
  truth.gyro_bias_b_radps.setZero();
  std::mt19937_64 rng(seed ^ 0xA5A5A5A5ULL);
  std::normal_distribution<double> n(0.0, 1.0);
  estimator::ErrorVector dx = estimator::ErrorVector::Zero();
  const core::earth::Radii r = core::earth::radii_of_curvature(truth.lat_rad);
  dx(ei::kPosition + 0) = sig.position_ned_m.x() * n(rng) / (r.meridian_m + truth.height_m);
  dx(ei::kPosition + 1) =
      sig.position_ned_m.y() * n(rng) / ((r.transverse_m + truth.height_m) * std::cos(truth.lat_rad));
  dx(ei::kPosition + 2) = sig.position_ned_m.z() * n(rng);
  for (int i = 0; i < 3; ++i) {
    dx(ei::kVelocity + i) = sig.velocity_ned_mps[i] * n(rng);
    dx(ei::kAttitude + i) = sig.attitude_rad[i] * n(rng);
  }
  dx(ei::kClockBias) = sig.clock_bias_m * n(rng);
  dx(ei::kClockDrift) = sig.clock_drift_mps * n(rng);
  // Errors are true minus estimated: the estimate is the truth moved by -dx.
  return estimator::inject_error(truth, -dx);
}

}  // namespace coopnav::sim
