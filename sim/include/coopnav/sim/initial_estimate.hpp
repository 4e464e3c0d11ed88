// How a simulated run starts the chief's filter: initial sigmas of a scenario (levelling
// and magnetometer alignment quality, biases from the grade's repeatability) and an
// initial estimate drawn from them, so the filter starts consistent with its covariance.
#pragma once

#include <cstdint>

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/truth.hpp"

namespace coopnav::sim {

estimator::InitialSigmas initial_sigmas(const Scenario& s);

// The navigation part of a truth state (position, velocity, attitude) at t_gps_ns; biases and the
// receiver clock are left at zero for the caller.
estimator::NavState to_nav_state(const TruthState& x, std::int64_t t_gps_ns);

// truth moved by one draw of the initial covariance (seeded); bias estimates start at zero
// whatever the truth's biases are (they are drawn from the repeatability by the IMU model).
estimator::NavState perturbed_initial_estimate(const estimator::NavState& truth,
                                               const estimator::InitialSigmas& sigmas, std::uint64_t seed);

}  // namespace coopnav::sim
