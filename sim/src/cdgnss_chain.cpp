#include "cdgnss_chain.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <optional>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/sim/raw_observables.hpp"

namespace coopnav::sim {

CdgnssChainStats apply_cdgnss_chain(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed,
                                    SensorStreams& streams) {
  // The receivers and engine the live services use (raw_observables.hpp): one receiver per
  // vehicle, shared errors keyed by time, so this chain and a live run draw the same sky.
  std::optional<gnss::CdgnssBaseline> latest;
  gnss::CdgnssEngine engine(nav, cdgnss_engine_options(s),
                            [&](const gnss::CdgnssBaseline& b) { latest = b; });
  const auto deputies = s.deputies();
  VehicleReceiver chief_rx(s, nav, seed, s.chief().id);
  std::vector<std::unique_ptr<VehicleReceiver>> deputy_rx;
  for (std::size_t j = 0; j < deputies.size(); ++j) {
    deputy_rx.push_back(std::make_unique<VehicleReceiver>(s, nav, seed, deputies[j]->id));
    engine.add_deputy(static_cast<gnss::DeputyId>(j + 1));
  }
  std::map<std::string, std::size_t> index_of;
  for (std::size_t j = 0; j < deputies.size(); ++j) index_of[deputies[j]->id] = j;

  // Baselines by (deputy index, cooperative epoch index).
  std::map<std::pair<std::size_t, long>, gnss::CdgnssBaseline> solved;
  CdgnssChainStats stats;
  const double dt = 1.0 / s.cooperative.rate_hz;
  const long epochs = static_cast<long>(std::floor(s.duration_s * s.cooperative.rate_hz + 1e-9));
  for (long k = 1; k <= epochs; ++k) {
    const double t = static_cast<double>(k) * dt;
    engine.push_chief(chief_rx.observe(t));
    for (std::size_t j = 0; j < deputies.size(); ++j) {
      if (!deputies[j]->present_at(t)) continue;  // a deputy out of its window sends no observation
      latest.reset();
      engine.push_deputy(static_cast<gnss::DeputyId>(j + 1), deputy_rx[j]->observe(t));
      if (latest) solved[{j, k}] = *latest;
    }
    ++stats.epochs;
  }

  std::vector<CooperativeMeasurement> kept;
  kept.reserve(streams.cooperative.size());
  for (CooperativeMeasurement& m : streams.cooperative) {
    const long k = std::lround(m.t_s * s.cooperative.rate_hz);
    const auto it = solved.find({index_of.at(m.deputy_id), k});
    if (it == solved.end() || (it->second.status != gnss::FixStatus::fixed &&
                               it->second.status != gnss::FixStatus::float_ambiguities)) {
      ++stats.dropped;
      continue;
    }
    (it->second.status == gnss::FixStatus::fixed ? stats.fixed : stats.floating) += 1;
    m.r_sd_ned_m = it->second.r_sd_ned_m;
    m.cov_r_sd_ned_m2 = it->second.cov_r_sd_ned_m2;
    kept.push_back(m);
  }
  streams.cooperative = std::move(kept);
  return stats;
}

}  // namespace coopnav::sim
