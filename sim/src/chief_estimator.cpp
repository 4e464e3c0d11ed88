#include "coopnav/sim/chief_estimator.hpp"

#include <cmath>
#include <numbers>

#include "coopnav/gnss/time.hpp"
#include "coopnav/sim/batch.hpp"
#include "coopnav/sim/initial_estimate.hpp"
#include "coopnav/sim/trajectory.hpp"

namespace coopnav::sim {

estimator_service::CoreConfig chief_core_config(const Scenario& s, const ChiefEstimatorInputs& in) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  estimator_service::CoreConfig c;
  c.vehicle = s.chief().id;
  c.filter = filter_config(s, in.cooperative);
  // Live measurements arrive after the IMU by the services' pairing waits (about a second of
  // simulated time): the history keeps 3 s for them. Only where a measurement is applied changes.
  c.filter.history_horizon_ns = 3'000'000'000;
  c.filter.history_capacity = static_cast<int>(std::ceil(3.5 * s.imu.rate_hz));
  c.pseudoranges = estimator_service::PseudorangeSource::simulated;
  c.navigation = in.nav;
  const double cam_sigma_rad = s.cooperative.camera_correlated_sigma_deg * kDeg;
  c.correlated_cooperative.cov_azel_rad2 = Eigen::Matrix2d::Identity() * cam_sigma_rad * cam_sigma_rad;
  c.correlated_cooperative.camera_correlation_time_s = s.cooperative.camera_correlation_time_s;
  c.correlated_cooperative.cov_r_sd_ned_m2 =
      s.cooperative.cdgnss_correlated_sigma_ned_m.cwiseAbs2().asDiagonal();
  c.correlated_cooperative.cdgnss_correlation_time_s = s.cooperative.cdgnss_correlation_time_s;
  const std::int64_t t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  c.t0_gps_ns = t0_ns;
  if (in.truth_initial_state) {
    const estimator::InitialSigmas sig = initial_sigmas(s);
    const std::shared_ptr<const Path> path = s.chief().path;
    c.initial_state =
        [path, origin = s.origin, duration_s = s.duration_s, t0_ns, sig, bias0_m = in.true_clock_bias_m0,
         drift_mps = s.gnss.receiver_clock_drift_mps, seed = in.seed](
            std::int64_t t_ns) -> std::optional<std::pair<estimator::NavState, estimator::InitialSigmas>> {
      const double t_s = static_cast<double>(t_ns - t0_ns) * 1e-9;
      if (t_s < 0.0 || t_s > duration_s) return std::nullopt;
      estimator::NavState truth = to_nav_state(truth_at(*path, origin, t_s), t_ns);
      truth.clock_bias_m = bias0_m + drift_mps * t_s;
      truth.clock_drift_mps = drift_mps;
      return std::pair{perturbed_initial_estimate(truth, sig, seed), sig};
    };
  }
  return c;
}

}  // namespace coopnav::sim
