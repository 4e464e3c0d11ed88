#include "coopnav/services/estimator/core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/alignment.hpp"
#include "coopnav/estimator/error_state.hpp"
#include "sensor_alignment.hpp"

namespace coopnav::estimator_service {
namespace {

namespace ei = estimator::error_index;
using core::kDeg_rad;
using core::earth::kSpeedOfLight_mps;

// A baseline and a LOS of one deputy epoch meet on the epoch's millisecond: the engine stamps a
// baseline at the deputy's measurement time (its time tag minus the receiver clock bias it
// estimates), the camera at its exposure; both lie within nanoseconds of the epoch.
std::int64_t epoch_key_ms(std::int64_t t_ns) { return (t_ns + 500'000) / 1'000'000; }

double seconds(std::int64_t dt_ns) { return static_cast<double>(dt_ns) * 1e-9; }

std::string printf_string(const char* format, auto... args) {
  char buf[768];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

// The filter's present 1-sigma uncertainty as InitialSigmas (position in metres).
estimator::InitialSigmas sigmas_of(const estimator::NavState& x, const estimator::ErrorCovariance& P) {
  auto sd = [&P](int i) { return std::sqrt(std::max(0.0, P(i, i))); };
  const auto r = core::earth::radii_of_curvature(x.lat_rad);
  estimator::InitialSigmas s;
  s.position_ned_m = Eigen::Vector3d(
      sd(ei::kPosition) * (r.meridian_m + x.height_m),
      sd(ei::kPosition + 1) * (r.transverse_m + x.height_m) * std::cos(x.lat_rad), sd(ei::kPosition + 2));
  for (int i = 0; i < 3; ++i) {
    s.velocity_ned_mps[i] = sd(ei::kVelocity + i);
    s.attitude_rad[i] = sd(ei::kAttitude + i);
    s.accel_bias_mps2[i] = sd(ei::kAccelBias + i);
    s.gyro_bias_radps[i] = sd(ei::kGyroBias + i);
  }
  s.clock_bias_m = sd(ei::kClockBias);
  s.clock_drift_mps = sd(ei::kClockDrift);
  return s;
}

// The initial sigmas as error variances in the error-state order (position in radians, metres).
Eigen::VectorXd variances_of(const estimator::NavState& x, const estimator::InitialSigmas& sig) {
  const auto r = core::earth::radii_of_curvature(x.lat_rad);
  Eigen::VectorXd v(estimator::kErrorStateDim);
  v << sig.position_ned_m.x() / (r.meridian_m + x.height_m),
      sig.position_ned_m.y() / ((r.transverse_m + x.height_m) * std::cos(x.lat_rad)), sig.position_ned_m.z(),
      sig.velocity_ned_mps, sig.attitude_rad, sig.accel_bias_mps2, sig.gyro_bias_radps, sig.clock_bias_m,
      sig.clock_drift_mps;
  return v.cwiseAbs2();
}

struct CoopPartial {
  std::optional<BaselineInput> baseline;
  std::optional<LosInput> los;
};

}  // namespace

std::string_view to_string(Phase p) {
  switch (p) {
    case Phase::waiting_for_imu:
      return "waiting_for_imu";
    case Phase::levelling:
      return "levelling";
    case Phase::aligning:
      return "aligning";
    case Phase::navigating:
      return "navigating";
    case Phase::stalled:
      return "stalled";
  }
  return "?";
}

const char* to_string(HeadingSource h) {
  switch (h) {
    case HeadingSource::automatic:
      return "auto";
    case HeadingSource::cooperative:
      return "cooperative";
    case HeadingSource::magnetometer:
      return "magnetometer";
    case HeadingSource::course:
      return "course";
  }
  return "?";
}

std::string filter_reason_id(estimator::Source s, estimator::Reason r) {
  return std::string("estimator.") + estimator::to_string(s) + "." + estimator::to_string(r);
}

struct EstimatorCore::Impl {
  CoreConfig config;
  estimator::CooperativeFilter filter;
  ReasonCounts rejected;
  gnss::NavigationData bus_nav;  // code_observables: orbits from gnss/ephemeris
  std::uint64_t ephemerides = 0, ionosphere_sets = 0, realignments = 0;
  gnss::CodeObservableRejects code_rejects;

  Phase phase = Phase::waiting_for_imu;
  std::int64_t phase_since_ns = 0;
  std::vector<std::string> events;
  std::vector<std::pair<std::string, std::int64_t>> fused_cooperative;
  bool timed_out = false;

  // queued inputs
  std::vector<estimator::ImuSample> imu_batch;
  std::deque<SimulatedEpoch> simulated;
  std::deque<gnss::ObservationEpoch> epochs;
  std::deque<MagInput> mags;
  std::deque<FixInput> fixes;
  bool any_fix = false;
  std::map<std::pair<std::int64_t, std::string>, CoopPartial> partial;
  std::deque<estimator::CooperativeObs> coop_ready;

  // run state
  bool initialized = false, course_pending = false;
  std::int64_t init_ns = 0, last_imu_ns = 0, first_imu_ns = 0, next_publish_ns = 0, moving_since_ns = 0;
  std::int64_t publish_dt_ns;
  // alignment from sensors
  std::deque<estimator::ImuSample> imu_window;
  detail::SensorAlignment alignment;
  std::string logged_category;
  std::int64_t align_started_ns = 0, last_wait_log_ns = 0, next_attempt_ns = 0, coarse_since_ns = 0,
               next_coarse_publish_ns = 0;
  std::map<std::string, int> invalid_notes;

  explicit Impl(CoreConfig c)
      : config(std::move(c)),
        filter(config.filter),
        publish_dt_ns(static_cast<std::int64_t>(1e9 / config.rate_hz)) {
    if (!(config.rate_hz >= 1e-3 && config.rate_hz <= 1e4))
      throw std::invalid_argument("estimator: rate_hz must be within [0.001, 10000] Hz");
  }

  void set_phase(Phase p, std::int64_t t_ns) {
    if (p == phase) return;
    events.push_back(std::string("phase ") + std::string(to_string(phase)) + " -> " +
                     std::string(to_string(p)));
    phase = p;
    phase_since_ns = t_ns;
  }

  double since_start_s(std::int64_t t_ns) const {
    return seconds(t_ns - (config.t0_gps_ns > 0 ? config.t0_gps_ns : first_imu_ns));
  }

  void note_invalid(const std::string& topic, std::int64_t t_ns, const char* what) {
    rejected.add("estimator.invalid_sample");
    int& n = invalid_notes[topic];
    if (++n > 5) return;
    events.push_back(printf_string(
        "aligning: %s sample at t=%.3f s %s, left out (counted as invalid_sample)%s", topic.c_str(),
        since_start_s(t_ns), what, n == 5 ? "; no more of these are printed" : ""));
  }

  void complete(const std::pair<std::int64_t, std::string>& key) {
    auto it = partial.find(key);
    if (it == partial.end() || !it->second.baseline || !it->second.los) return;
    const BaselineInput& b = *it->second.baseline;
    const LosInput& l = *it->second.los;
    estimator::CooperativeObs o;
    o.deputy_id = key.second;
    o.t_gps_ns = b.t_gps_ns;  // the engine's measurement time (the LOS is on the same epoch)
    o.az_rad = l.az_rad;
    o.el_rad = l.el_rad;
    o.cov_azel_rad2 = l.cov_azel_rad2;
    o.r_sd_ned_m = b.r_sd_ned_m;
    o.cov_r_sd_ned_m2 = b.cov_r_sd_ned_m2;
    const CorrelatedCooperativeErrors& c = config.correlated_cooperative;
    o.cov_azel_correlated_rad2 = c.cov_azel_rad2;
    o.camera_correlation_time_s = c.camera_correlation_time_s;
    o.cov_r_sd_correlated_ned_m2 = c.cov_r_sd_ned_m2;
    o.cdgnss_correlation_time_s = c.cdgnss_correlation_time_s;
    coop_ready.push_back(o);
    partial.erase(it);
  }

  // Satellite positions at transmission for a receiver near r_rx (light time and Sagnac).
  std::vector<estimator::PseudorangeObs> simulated_pseudoranges(const SimulatedEpoch& e,
                                                                const Eigen::Vector3d& r_rx) {
    std::vector<estimator::PseudorangeObs> out;
    constexpr double kNominalTau_s = 0.075;
    for (const SimulatedPseudorange& s : e.satellites) {
      if (!(s.pseudorange_m > 0.0) || !std::isfinite(s.pseudorange_m) || !config.navigation) {
        rejected.add("estimator.unusable_satellite");
        continue;
      }
      const auto sat = config.navigation->satellite_state(
          {gnss::Constellation::gps, s.prn}, e.t_gps_ns - static_cast<std::int64_t>(kNominalTau_s * 1e9));
      if (!sat) {
        rejected.add("estimator.unusable_satellite");
        continue;
      }
      double tau_s = kNominalTau_s;
      Eigen::Vector3d r_tx = sat->r_ecef_m;
      for (int it = 0; it < 3; ++it) {
        r_tx = sat->r_ecef_m + sat->v_ecef_mps * (kNominalTau_s - tau_s);
        const Eigen::Vector3d r_rot =
            Eigen::AngleAxisd(-core::earth::kRotationRate_radps * tau_s, Eigen::Vector3d::UnitZ()) * r_tx;
        tau_s = (r_rot - r_rx).norm() / kSpeedOfLight_mps;
      }
      estimator::PseudorangeObs o;
      o.sat_id = s.prn;
      o.r_sat_ecef_m = r_tx;
      o.sat_clock_bias_m =
          (sat->clock_bias_s + sat->clock_drift_sps * (kNominalTau_s - tau_s)) * kSpeedOfLight_mps;
      o.pseudorange_m = s.pseudorange_m;
      o.sigma_m = s.sigma_m;
      out.push_back(o);
    }
    return out;
  }

  // A receiver's epoch: the gnss library's code observables (ionosphere removed, satellite states
  // at transmission) as the filter's pseudoranges; r_rx_ecef_m places the Klobuchar model.
  std::vector<estimator::PseudorangeObs> measured_pseudoranges(const gnss::ObservationEpoch& e,
                                                               const Eigen::Vector3d& r_rx_ecef_m) {
    std::vector<estimator::PseudorangeObs> out;
    const gnss::CodeObservableRejects before = code_rejects;
    for (const gnss::CodeObservable& c :
         gnss::code_observables(e, bus_nav, r_rx_ecef_m, config.code, code_rejects)) {
      estimator::PseudorangeObs o;
      o.sat_id = static_cast<int>(c.satellite.system) * 100 + c.satellite.prn;
      o.r_sat_ecef_m = c.r_sat_ecef_m;
      o.sat_clock_bias_m = c.sat_clock_bias_m;
      o.pseudorange_m = c.pseudorange_m;  // the ionosphere is already out (iono_delay_m stays 0)
      o.has_doppler = c.has_doppler;
      o.range_rate_mps = c.range_rate_mps;
      o.v_sat_ecef_mps = c.v_sat_ecef_mps;
      o.sat_clock_drift_mps = c.sat_clock_drift_mps;
      out.push_back(o);
    }
    rejected.add("estimator.no_ephemeris", code_rejects.no_ephemeris - before.no_ephemeris);
    rejected.add("estimator.no_usable_signal", code_rejects.no_usable_signal - before.no_usable_signal);
    rejected.add("estimator.unhealthy_satellite", code_rejects.unhealthy - before.unhealthy);
    // Satellites of constellations the vehicle does not use are configuration, not rejections.
    return out;
  }

  void initialize(const estimator::NavState& x0, const estimator::InitialSigmas& sig) {
    filter.initialize(x0, sig);
    init_ns = x0.t_gps_ns;
    last_imu_ns = init_ns;
    next_publish_ns = (init_ns / publish_dt_ns + 1) * publish_dt_ns;
    initialized = true;
  }

  // The alignment from sensors, with what is queued. Returns the samples after the alignment
  // epoch (to propagate now) once aligned; nullopt while it waits.
  std::optional<std::vector<estimator::ImuSample>> align(std::int64_t now_ns, std::vector<NavOutput>& out);

  void propagate_and_update(const std::vector<estimator::ImuSample>& samples, std::int64_t now_ns,
                            std::vector<NavOutput>& out);
  NavOutput nav_output(std::int64_t t_ns) const;
  std::vector<NavOutput> step_once(std::int64_t now_gps_ns);
};

std::optional<std::vector<estimator::ImuSample>> EstimatorCore::Impl::align(std::int64_t now_ns,
                                                                            std::vector<NavOutput>& out) {
  // The timeout counts from the run's start (a simulated clock runs before it during the lead),
  // with or without an IMU sample: a vehicle whose IMU never speaks times out too.
  if (align_started_ns == 0 && now_ns >= config.t0_gps_ns) align_started_ns = now_ns;
  for (const auto& x : imu_batch) {
    if (!x.specific_force_b_mps2.allFinite() || !x.angular_rate_b_radps.allFinite()) {
      note_invalid("imu", x.t_gps_ns, "non-finite");
      continue;
    }
    if (!imu_window.empty() && x.t_gps_ns <= imu_window.back().t_gps_ns) {
      rejected.add("estimator.stale_imu");
      continue;
    }
    imu_window.push_back(x);
  }
  // The window slides: what falls out of it never reaches the filter.
  const std::int64_t window_ns = static_cast<std::int64_t>(config.align.window_s * 1e9);
  while (!imu_window.empty() && imu_window.front().t_gps_ns < imu_window.back().t_gps_ns - window_ns) {
    imu_window.pop_front();
    rejected.add("estimator.stale_imu");
  }
  {
    // Without an IMU sample the window is the run clock's last window_s: nothing older is kept.
    if (!imu_window.empty()) last_imu_ns = imu_window.back().t_gps_ns;
    const std::int64_t from_ns = imu_window.empty() ? now_ns - window_ns : imu_window.front().t_gps_ns;
    while (!fixes.empty() && fixes.front().t_gps_ns < from_ns) fixes.pop_front();
    while (!epochs.empty() && epochs.front().t_gps_ns < from_ns) epochs.pop_front();
    while (!simulated.empty() && simulated.front().t_gps_ns < from_ns) simulated.pop_front();
    std::sort(coop_ready.begin(), coop_ready.end(),
              [](const auto& a, const auto& b) { return a.t_gps_ns < b.t_gps_ns; });
    while (!coop_ready.empty() && coop_ready.front().t_gps_ns < from_ns) coop_ready.pop_front();
    std::deque<MagInput> kept;
    for (auto& g : mags) {
      if (g.t_gps_ns < from_ns) continue;
      const bool finite = g.has_heading ? std::isfinite(g.heading_rad) && std::isfinite(g.heading_sigma_rad)
                                        : g.field_b_nt.allFinite();
      if (!finite)
        note_invalid("mag", g.t_gps_ns, "non-finite");
      else
        kept.push_back(g);
    }
    mags.swap(kept);
  }
  // After a stall the phase stays `stalled` (vehicle/status: degraded) until the filter runs again.
  if (phase != Phase::stalled) {
    if (imu_window.empty())
      set_phase(Phase::waiting_for_imu, now_ns);
    else if (!alignment.coarse)
      set_phase(Phase::levelling, now_ns);
  }
  if (last_imu_ns >= next_attempt_ns || imu_window.empty()) {
    next_attempt_ns = last_imu_ns + 500'000'000;  // every 0.5 s of sample time
    // Deputies are there when their baselines arrive in the window (paired or not). The
    // alignment waits (within coop_wait_s) until every deputy heard has a paired epoch in the
    // window: each one adds geometry to the cooperative heading fit.
    std::set<std::string> heard, paired;
    const std::int64_t window_from_ns = imu_window.empty() ? 0 : imu_window.front().t_gps_ns;
    for (const auto& [key, half] : partial)
      if (half.baseline && key.first * 1'000'000 >= window_from_ns) heard.insert(key.second);
    for (const auto& o : coop_ready) {
      if (o.t_gps_ns < window_from_ns) continue;
      paired.insert(o.deputy_id);
      heard.insert(o.deputy_id);
    }
    const bool pairs_missing = !heard.empty() && paired.size() < heard.size();
    // coop_wait_s 0: no wait, so no coarse nav either (the camera then has no attitude before the
    // alignment, and the heading comes from the magnetometer).
    const bool within_coop_wait =
        config.align.coop_wait_s > 0.0 &&
        (coarse_since_ns == 0 || seconds(now_ns - coarse_since_ns) < config.align.coop_wait_s);
    alignment = detail::align_from_sensors(
        config, detail::AlignmentInputs{imu_window, fixes, any_fix, mags, coop_ready,
                                        pairs_missing && within_coop_wait});
    if (alignment.coarse && coarse_since_ns == 0) coarse_since_ns = now_ns;
  }
  if (alignment.coarse && phase != Phase::stalled) set_phase(Phase::aligning, now_ns);
  if (alignment.coarse && !imu_window.empty() && imu_window.back().t_gps_ns >= next_coarse_publish_ns) {
    next_coarse_publish_ns = (imu_window.back().t_gps_ns / publish_dt_ns + 1) * publish_dt_ns;
    NavOutput o;
    o.t_gps_ns = imu_window.back().t_gps_ns;
    o.aligning = true;
    o.x = alignment.x0;
    o.error_variances = variances_of(alignment.x0, alignment.sigmas);
    out.push_back(std::move(o));
  }
  if (!alignment.ok) {
    if (alignment.category != logged_category || now_ns - last_wait_log_ns > 5'000'000'000) {
      logged_category = alignment.category;
      last_wait_log_ns = now_ns;
      events.push_back("aligning from sensors: waiting: " + alignment.waiting);
    }
    if (config.align.timeout_s > 0 && align_started_ns > 0 &&
        seconds(now_ns - align_started_ns) > config.align.timeout_s && !timed_out) {
      timed_out = true;
      events.push_back(printf_string("alignment from sensors timed out after %.0f s: %s",
                                     config.align.timeout_s, alignment.waiting.c_str()));
    }
    return std::nullopt;
  }
  const estimator::NavState x0 = alignment.x0;
  initialize(x0, alignment.sigmas);
  course_pending = alignment.course_pending;
  // The window after the alignment epoch is propagated now; before it, it never reaches the filter.
  std::vector<estimator::ImuSample> after;
  for (const auto& x : imu_window) {
    if (x.t_gps_ns > init_ns)
      after.push_back(x);
    else
      rejected.add("estimator.stale_imu");
  }
  imu_window.clear();
  events.push_back(printf_string("aligned at t=%.2f s from sensors after %.1f s of waiting",
                                 since_start_s(init_ns), seconds(now_ns - align_started_ns)));
  for (const auto& l : alignment.report) events.push_back(l);
  set_phase(course_pending ? Phase::aligning : Phase::navigating, now_ns);
  return after;
}

NavOutput EstimatorCore::Impl::nav_output(std::int64_t t_ns) const {
  NavOutput o;
  o.t_gps_ns = t_ns;
  o.aligning = course_pending;
  o.x = filter.state();
  o.error_variances = filter.covariance().diagonal();
  const double interval_s =
      config.filter.cooperative_interval_s > 0 ? config.filter.cooperative_interval_s : 1.0;
  for (const auto& d : filter.deputies()) {
    if (d.last_fused_t_gps_ns > 0 &&
        seconds(t_ns - d.last_fused_t_gps_ns) <= config.deputy_window_s + interval_s)
      o.deputies_used.push_back(d.deputy_id);
  }
  return o;
}

void EstimatorCore::Impl::propagate_and_update(const std::vector<estimator::ImuSample>& samples,
                                               std::int64_t now_ns, std::vector<NavOutput>& out) {
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const estimator::ImuSample& sample = samples[k];
    const std::int64_t t_ns = sample.t_gps_ns;
    if (t_ns <= last_imu_ns) {
      rejected.add("estimator.stale_imu");
      continue;
    }
    const estimator::UpdateOutcome propagated = filter.propagate(sample);
    if (!propagated.fused && propagated.reason == estimator::Reason::imu_gap) {
      // A gap the filter cannot bridge (FilterConfig::max_imu_interval_ns): the process stalled or
      // the IMU stream stopped, and the samples in between are gone. Propagating over it would be
      // a guess; the filter aligns again as at the start.
      ++realignments;
      events.push_back(
          printf_string("IMU gap of %.1f s at t=%.2f s, beyond the filter's %.1f s: aligning again (%s)",
                        seconds(t_ns - filter.state().t_gps_ns), since_start_s(t_ns),
                        seconds(config.filter.max_imu_interval_ns),
                        config.initial_state ? "from the given initial state" : "from sensors"));
      set_phase(Phase::stalled, now_ns);
      initialized = false;
      course_pending = false;
      moving_since_ns = 0;
      alignment = detail::SensorAlignment{};
      logged_category.clear();
      coarse_since_ns = next_attempt_ns = 0;
      align_started_ns = now_ns;
      imu_window.clear();
      // The next alignment starts with this sample and the rest of the batch.
      imu_batch.assign(samples.begin() + static_cast<std::ptrdiff_t>(k), samples.end());
      return;
    }
    if (propagated.fused && phase == Phase::stalled) set_phase(Phase::navigating, now_ns);
    last_imu_ns = t_ns;

    const estimator::NavState& st = filter.state();
    const Eigen::Vector3d r_rx = core::ecef_from_geodetic(st.lat_rad, st.lon_rad, st.height_m);
    while (!simulated.empty() && simulated.front().t_gps_ns <= t_ns) {
      const auto prs = simulated_pseudoranges(simulated.front(), r_rx);
      if (simulated.front().t_gps_ns > init_ns) filter.update_pseudoranges(simulated.front().t_gps_ns, prs);
      simulated.pop_front();
    }
    while (!epochs.empty() && epochs.front().t_gps_ns <= t_ns) {
      const auto prs = measured_pseudoranges(epochs.front(), r_rx);
      if (epochs.front().t_gps_ns > init_ns) filter.update_pseudoranges(epochs.front().t_gps_ns, prs);
      epochs.pop_front();
    }
    if (course_pending) {
      // The heading from where the vehicle goes, once its speed has held for a second.
      const estimator::NavState& s = filter.state();
      if (s.v_ned_mps.head<2>().norm() < config.course_min_speed_mps)
        moving_since_ns = 0;
      else if (moving_since_ns == 0)
        moving_since_ns = t_ns;
      if (moving_since_ns > 0 && t_ns - moving_since_ns >= 1'000'000'000) {
        const estimator::ErrorCovariance& P = filter.covariance();
        const estimator::CourseHeading ch =
            estimator::heading_from_course(s.v_ned_mps, P.block<2, 2>(ei::kVelocity, ei::kVelocity),
                                           config.course_min_speed_mps, config.course_heading_sigma_rad);
        if (ch.ok) {
          estimator::NavState x = s;
          const Eigen::Vector3d e = estimator::euler_321_rad(s.q_nb);
          x.q_nb = estimator::q_nb_from_euler_321(ch.heading_rad, e.y(), e.z());
          estimator::InitialSigmas sg = sigmas_of(s, P);
          sg.attitude_rad.z() = ch.sigma_rad;
          filter.initialize(x, sg);
          init_ns = x.t_gps_ns;  // measurements stamped before it are outside the new filter's history
          course_pending = false;
          events.push_back(
              printf_string("heading from the course over ground at t=%.2f s: %.2f deg, sigma %.2f deg "
                            "(speed %.2f m/s, the filter's heading was %.2f deg)",
                            since_start_s(t_ns), ch.heading_rad / kDeg_rad, ch.sigma_rad / kDeg_rad,
                            ch.speed_mps, e.x() / kDeg_rad));
          set_phase(Phase::navigating, now_ns);
        }
      }
    }
    while (!mags.empty() && mags.front().t_gps_ns <= t_ns) {
      const MagInput& g = mags.front();
      if (g.has_heading && g.t_gps_ns > init_ns)
        filter.update_magnetometer_heading(g.t_gps_ns, g.heading_rad, g.heading_sigma_rad);
      mags.pop_front();
    }
    // Cooperative pairs are older than the IMU by the pairing waits: applied at their own stamp.
    std::sort(coop_ready.begin(), coop_ready.end(),
              [](const auto& a, const auto& b) { return a.t_gps_ns < b.t_gps_ns; });
    while (!coop_ready.empty() && coop_ready.front().t_gps_ns <= t_ns) {
      if (coop_ready.front().t_gps_ns > init_ns) {
        const auto outcome = filter.update_cooperative(coop_ready.front());
        if (outcome.fused && config.record_fused_cooperative)
          fused_cooperative.emplace_back(coop_ready.front().deputy_id, coop_ready.front().t_gps_ns);
      }
      coop_ready.pop_front();
    }
    if (t_ns >= next_publish_ns) {
      next_publish_ns += publish_dt_ns;
      out.push_back(nav_output(t_ns));
    }
  }
  imu_batch.clear();
}

EstimatorCore::EstimatorCore(CoreConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
EstimatorCore::~EstimatorCore() = default;

void EstimatorCore::add_imu(std::string_view vehicle, const estimator::ImuSample& s) {
  if (vehicle != impl_->config.vehicle) return impl_->rejected.add("estimator.wrong_vehicle");
  impl_->imu_batch.push_back(s);
}

void EstimatorCore::add_mag(std::string_view vehicle, const MagInput& m) {
  if (vehicle != impl_->config.vehicle) return impl_->rejected.add("estimator.wrong_vehicle");
  impl_->mags.push_back(m);
}

void EstimatorCore::add_fix(std::string_view vehicle, const FixInput& f) {
  // Every vehicle's receiver publishes gnss/fix: another's is not for this filter, and only the
  // alignment uses fixes.
  if (vehicle != impl_->config.vehicle) return;
  impl_->any_fix = true;
  if (!std::isfinite(f.lat_rad) || !std::isfinite(f.lon_rad) || !std::isfinite(f.height_m) ||
      std::abs(f.lat_rad) > std::numbers::pi / 2)
    return impl_->note_invalid("gnss/fix", f.t_gps_ns, "with a non-finite or impossible position");
  if (!f.has_solution) return impl_->note_invalid("gnss/fix", f.t_gps_ns, "without a solution (status none)");
  // Kept while navigating too, a few only: a stall realigns on the fixes of its new window.
  impl_->fixes.push_back(f);
  while (impl_->fixes.size() > 64) impl_->fixes.pop_front();
}

void EstimatorCore::add_gnss_epoch(std::string_view vehicle, const gnss::ObservationEpoch& e) {
  // Every deputy publishes gnss/raw for the chief's CDGNSS engine: normal swarm traffic.
  if (vehicle != impl_->config.vehicle) return;
  impl_->epochs.push_back(e);
}

void EstimatorCore::add_simulated_epoch(std::string_view vehicle, const SimulatedEpoch& e) {
  if (vehicle != impl_->config.vehicle) return;
  impl_->rejected.add("estimator.unusable_satellite", e.unusable);
  impl_->simulated.push_back(e);
}

void EstimatorCore::add_baseline(std::string_view chief, const BaselineInput& b) {
  if (chief != impl_->config.vehicle) return impl_->rejected.add("estimator.wrong_vehicle");
  const auto key = std::make_pair(epoch_key_ms(b.t_gps_ns), b.deputy);
  impl_->partial[key].baseline = b;
  impl_->complete(key);
}

void EstimatorCore::add_los(std::string_view chief, const LosInput& l) {
  if (chief != impl_->config.vehicle) return impl_->rejected.add("estimator.wrong_vehicle");
  const auto key = std::make_pair(epoch_key_ms(l.t_gps_ns), l.deputy);
  impl_->partial[key].los = l;
  impl_->complete(key);
}

bool EstimatorCore::add_ephemeris(const gnss::Ephemeris& e) {
  if (!impl_->bus_nav.add(e)) {
    impl_->rejected.add("estimator.bad_ephemeris");
    return false;
  }
  ++impl_->ephemerides;
  return true;
}

bool EstimatorCore::add_ionosphere(const gnss::IonosphereUtc& p) {
  if (!impl_->bus_nav.set_ionosphere_utc(p)) {
    impl_->rejected.add("estimator.bad_ephemeris");
    return false;
  }
  ++impl_->ionosphere_sets;
  return true;
}

void EstimatorCore::refuse(std::string_view reason, std::uint64_t n) { impl_->rejected.add(reason, n); }

std::vector<NavOutput> EstimatorCore::Impl::step_once(std::int64_t now_gps_ns) {
  Impl& s = *this;
  std::vector<NavOutput> out;
  // Halves that found no partner within the filter's history are counted and dropped.
  // (on the run clock until the first IMU sample, so that a vehicle without IMU keeps no backlog)
  const std::int64_t pairing_ref_ns = s.last_imu_ns > 0 ? s.last_imu_ns : now_gps_ns;
  while (!s.partial.empty() &&
         s.partial.begin()->first.first * 1'000'000 < pairing_ref_ns - s.config.pairing_horizon_ns) {
    s.rejected.add("estimator.unpaired_cooperative");
    s.partial.erase(s.partial.begin());
  }
  std::stable_sort(s.imu_batch.begin(), s.imu_batch.end(),
                   [](const auto& a, const auto& b) { return a.t_gps_ns < b.t_gps_ns; });
  if (s.first_imu_ns == 0 && !s.imu_batch.empty()) s.first_imu_ns = s.imu_batch.front().t_gps_ns;
  std::vector<estimator::ImuSample> samples;
  if (!s.initialized) {
    if (s.config.initial_state) {
      if (s.imu_batch.empty()) {
        if (s.phase != Phase::stalled) s.set_phase(Phase::waiting_for_imu, now_gps_ns);
        return out;
      }
      const auto given = s.config.initial_state(s.imu_batch.front().t_gps_ns);
      if (!given) {
        s.rejected.add("estimator.stale_imu", s.imu_batch.size());
        s.imu_batch.clear();
        return out;
      }
      // A state the filter cannot propagate to the first sample (older than its IMU limit) would
      // stall at once: refused, and the samples with it.
      if (s.imu_batch.front().t_gps_ns - given->first.t_gps_ns > s.config.filter.max_imu_interval_ns) {
        s.rejected.add("estimator.initial_state_too_old");
        s.rejected.add("estimator.stale_imu", s.imu_batch.size());
        s.imu_batch.clear();
        return out;
      }
      s.initialize(given->first, given->second);
      s.events.push_back(
          printf_string("aligned at t=%.2f s from the given initial state", s.since_start_s(s.init_ns)));
      s.set_phase(Phase::navigating, now_gps_ns);
      samples.swap(s.imu_batch);
    } else {
      auto after = s.align(now_gps_ns, out);
      s.imu_batch.clear();
      if (!after) return out;
      samples = std::move(*after);
    }
  } else {
    samples.swap(s.imu_batch);
  }
  s.propagate_and_update(samples, now_gps_ns, out);
  return out;
}

std::vector<NavOutput> EstimatorCore::step(std::int64_t now_gps_ns) {
  std::vector<NavOutput> out;
  // A stall leaves the rest of the batch for the next alignment, which runs at once; each round
  // must leave fewer samples, so that the loop ends whatever the initial-state callback returns.
  std::size_t before = 0;
  do {
    before = impl_->imu_batch.size();
    auto more = impl_->step_once(now_gps_ns);
    out.insert(out.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
  } while (!impl_->initialized && !impl_->imu_batch.empty() && impl_->imu_batch.size() < before);
  return out;
}

Phase EstimatorCore::phase() const { return impl_->phase; }
bool EstimatorCore::aligned() const { return impl_->initialized; }
std::int64_t EstimatorCore::phase_since_gps_ns() const { return impl_->phase_since_ns; }
bool EstimatorCore::alignment_timed_out() const { return impl_->timed_out; }
const std::string& EstimatorCore::waiting_for() const {
  static const std::string kNone;
  return impl_->initialized ? kNone : impl_->alignment.waiting;
}
std::vector<std::string> EstimatorCore::take_events() { return std::exchange(impl_->events, {}); }
std::vector<std::pair<std::string, std::int64_t>> EstimatorCore::take_fused_cooperative() {
  return std::exchange(impl_->fused_cooperative, {});
}
const CoreConfig& EstimatorCore::config() const { return impl_->config; }
const estimator::CooperativeFilter& EstimatorCore::filter() const { return impl_->filter; }
const ReasonCounts& EstimatorCore::rejections() const { return impl_->rejected; }
std::uint64_t EstimatorCore::realignments() const { return impl_->realignments; }
std::int64_t EstimatorCore::first_imu_gps_ns() const { return impl_->first_imu_ns; }
std::uint64_t EstimatorCore::ephemerides() const { return impl_->ephemerides; }
std::uint64_t EstimatorCore::ionosphere_sets() const { return impl_->ionosphere_sets; }

}  // namespace coopnav::estimator_service
