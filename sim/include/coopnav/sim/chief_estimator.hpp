// The one place a scenario becomes the chief's estimator: the batch runner (coopnav sim, coopnav
// paper) and the live estimator (coopnav estimator --scenario) both drive the estimator service's
// core with this configuration, so that the live filter is the filter whose figures
// docs/results.md reports.
#pragma once

#include <cstdint>
#include <memory>

#include "coopnav/services/estimator/core.hpp"
#include "coopnav/sim/scenario.hpp"

namespace coopnav::gnss {
class NavigationData;
}

namespace coopnav::sim {

struct ChiefEstimatorInputs {
  std::shared_ptr<const gnss::NavigationData> nav;  // the scenario's orbits (simulated pseudoranges)
  double true_clock_bias_m0 = 0.0;                  // SensorStreams::true_receiver_clock_bias_m0
  std::uint64_t seed = 0;                           // the run's: draws the initial estimate
  bool cooperative = true;                          // false: the non-cooperative filter
  bool truth_initial_state = true;  // start from the perturbed truth (else: align from sensors)
};

// The filter (filter_config), measurement-level pseudoranges on the scenario's orbits, the
// correlated cooperative error model, a history long enough for the live services' pairing waits,
// and (truth_initial_state) the initial state: the chief's truth at the first IMU stamp perturbed
// by one draw of the initial covariance.
estimator_service::CoreConfig chief_core_config(const Scenario& s, const ChiefEstimatorInputs& in);

}  // namespace coopnav::sim
