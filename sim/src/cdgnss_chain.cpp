#include "cdgnss_chain.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "coopnav/estimator/geodesy.hpp"
#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/observable_simulator.hpp"

namespace coopnav::sim {
namespace {

struct EcefState {
  Eigen::Vector3d r, v;
};

EcefState ecef_of(const TruthState& x) {
  return {estimator::geodesy::geodetic_to_ecef(x.lat_rad, x.lon_rad, x.height_m),
          estimator::geodesy::C_en(x.lat_rad, x.lon_rad) * x.v_ned_mps};
}

}  // namespace

CdgnssChainStats apply_cdgnss_chain(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed,
                                    SensorStreams& streams) {
  gnss::ObservableSimOptions o;
  o.seed = seed * 7919 + 17;
  o.galileo = false;          // the scenario's navigation file may hold GPS only
  o.second_frequency = true;  // L1 + L2: fast, reliable fixes at the cooperative rate
  o.elevation_mask_deg = s.gnss.elevation_mask_deg;
  gnss::ObservableSimulator simulator(nav, o);

  gnss::CdgnssOptions options;
  options.mode = gnss::CdgnssMode::moving_base;
  options.frequencies = 2;
  options.gps = true;
  options.galileo = false;
  std::optional<gnss::CdgnssBaseline> latest;
  gnss::CdgnssEngine engine(nav, options, [&](const gnss::CdgnssBaseline& b) { latest = b; });

  const auto deputies = s.deputies();
  const int chief_rx = simulator.add_receiver();
  std::vector<int> deputy_rx;
  for (std::size_t j = 0; j < deputies.size(); ++j) {
    deputy_rx.push_back(simulator.add_receiver());
    engine.add_deputy(static_cast<gnss::DeputyId>(j + 1));
  }
  std::map<std::string, std::size_t> index_of;
  for (std::size_t j = 0; j < deputies.size(); ++j) index_of[deputies[j]->id] = j;

  const gnss::GpsTimeNs t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  // Baselines by (deputy index, cooperative epoch index).
  std::map<std::pair<std::size_t, long>, gnss::CdgnssBaseline> solved;
  CdgnssChainStats stats;
  const double dt = 1.0 / s.cooperative.rate_hz;
  const long epochs = static_cast<long>(std::floor(s.duration_s * s.cooperative.rate_hz + 1e-9));
  for (long k = 1; k <= epochs; ++k) {
    const double t = static_cast<double>(k) * dt;
    const gnss::GpsTimeNs t_ns = t0_ns + static_cast<gnss::GpsTimeNs>(std::llround(t * 1e9));
    const EcefState chief = ecef_of(truth_at(*s.chief().path, s.origin, t));
    engine.push_chief(simulator.observe(chief_rx, t_ns, chief.r, chief.v, 2));
    for (std::size_t j = 0; j < deputies.size(); ++j) {
      const EcefState d = ecef_of(truth_at(*deputies[j]->path, s.origin, t));
      latest.reset();
      engine.push_deputy(static_cast<gnss::DeputyId>(j + 1), simulator.observe(deputy_rx[j], t_ns, d.r, d.v, 1));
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
