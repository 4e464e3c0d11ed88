// Private: the cooperative measurement's CDGNSS half through the real chain:
// raw observables of the chief and every deputy (gnss::ObservableSimulator) into
// the CDGNSS engine (RTKLIB, moving base, chief = base), whose baselines and
// covariances replace the measurement-level ones.
#pragma once

#include <cstdint>

#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"

namespace coopnav::gnss {
class NavigationData;
}

namespace coopnav::sim {

struct CdgnssChainStats {
  std::uint64_t epochs = 0;  // cooperative epochs simulated
  std::uint64_t fixed = 0, floating = 0;
  std::uint64_t dropped = 0;  // cooperative measurements without a fixed or float baseline
};

// Replaces r_sd_ned_m / cov_r_sd_ned_m2 of every cooperative measurement with the
// engine's baseline of the same epoch; measurements without a fixed or float
// baseline are removed (and counted).
CdgnssChainStats apply_cdgnss_chain(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed,
                                    SensorStreams& streams);

}  // namespace coopnav::sim
