#include "coopnav/gnss/cdgnss_rinex.hpp"

#include <stdexcept>

#include "coopnav/gnss/rinex.hpp"

namespace coopnav::gnss {

CdgnssRinexRun run_cdgnss_rinex(const std::string& base_obs, const std::string& rover_obs,
                                const std::vector<std::string>& nav_files, CdgnssOptions options,
                                const RinexNavFixes& fixes) {
  const RinexObservations base = read_rinex_observations(base_obs, 2);
  const RinexObservations rover = read_rinex_observations(rover_obs, 1);
  NavigationData nav = NavigationData::from_rinex(nav_files);
  if (fixes.clamp_galileo_accuracy) nav.clamp_galileo_accuracy();
  if (options.mode != CdgnssMode::moving_base && options.base_ecef_m.isZero()) {
    if (base.approx_position_ecef_m.norm() < 6.0e6) {
      throw std::invalid_argument("'" + base_obs + "' has no APPROX POSITION XYZ: give the base position");
    }
    options.base_ecef_m = base.approx_position_ecef_m;
  }
  CdgnssRinexRun run;
  run.chief_epochs = base.epochs.size();
  run.deputy_epochs = rover.epochs.size();
  run.baselines.reserve(rover.epochs.size());
  constexpr DeputyId kRover = 1;
  CdgnssEngine engine(nav, options, [&run](const CdgnssBaseline& b) { run.baselines.push_back(b); });
  engine.add_deputy(kRover);
  // Merge the two files by time tag: the chief's epoch first when both carry the same time.
  std::size_t ib = 0;
  for (const ObservationEpoch& r : rover.epochs) {
    while (ib < base.epochs.size() && base.epochs[ib].t_gps_ns <= r.t_gps_ns)
      engine.push_chief(base.epochs[ib++]);
    engine.push_deputy(kRover, r);
  }
  while (ib < base.epochs.size()) engine.push_chief(base.epochs[ib++]);
  run.health = *engine.health(kRover);
  run.chief_health = engine.chief_health();
  return run;
}

}  // namespace coopnav::gnss
