#include "sensor_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>

#include "coopnav/core/units.hpp"
#include "coopnav/estimator/alignment.hpp"
#include "coopnav/estimator/earth.hpp"

namespace coopnav::estimator_service::detail {
namespace {

using core::kDeg_rad;

}  // namespace

SensorAlignment align_from_sensors(const CoreConfig& cfg, const AlignmentInputs& in) {
  const AlignmentOptions& opt = cfg.align;
  const estimator::FilterConfig& config = cfg.filter;
  const auto& imu = in.imu;
  SensorAlignment a;
  auto wait = [&a](const char* category, std::string why) {
    a.ok = false;
    a.category = category;
    a.waiting = std::move(why);
    return a;
  };
  char buf[512];
  if (imu.empty()) return wait("imu", "no imu sample of this vehicle yet");
  const double span_s = static_cast<double>(imu.back().t_gps_ns - imu.front().t_gps_ns) * 1e-9;
  const double dt_s = span_s / static_cast<double>(std::max<std::size_t>(1, imu.size() - 1));
  if (span_s < opt.window_s - 1.5 * dt_s) {
    std::snprintf(buf, sizeof buf, "collecting imu: %.1f of %.1f s", span_s, opt.window_s);
    return wait("collecting", buf);
  }
  // The fix nearest the window's middle sets the alignment epoch: the mean specific force
  // levels to the window's mean attitude, about the attitude at its middle.
  const std::int64_t t_mid_ns = (imu.front().t_gps_ns + imu.back().t_gps_ns) / 2;
  const FixInput* fix = nullptr;
  for (const auto& f : in.fixes) {
    const std::int64_t t = f.t_gps_ns;
    if (t < imu.front().t_gps_ns || t >= imu.back().t_gps_ns) continue;
    if (fix == nullptr || std::llabs(t - t_mid_ns) < std::llabs(fix->t_gps_ns - t_mid_ns)) fix = &f;
  }
  if (fix == nullptr)
    return wait("fix", in.any_fix_seen ? "no usable gnss/fix of this vehicle within the imu window"
                                       : "no gnss/fix of this vehicle yet (position, velocity)");
  const double lat = fix->lat_rad, height = fix->height_m;

  estimator::StaticWindowLimits limits;
  limits.gravity_mps2 = estimator::earth::gravity_ned_mps2(lat, height).norm();
  limits.max_force_error_mps2 = opt.max_force_error_mps2;
  limits.max_force_spread_mps2 = opt.max_spread_mps2;
  limits.max_mean_rate_radps = opt.max_rate_deg_s * kDeg_rad;
  const std::vector<estimator::ImuSample> window(imu.begin(), imu.end());
  const estimator::StaticWindow w = estimator::assess_static_window(window, limits);
  if (!w.ok) {
    std::snprintf(
        buf, sizeof buf,
        "not quasi-static over the last %.1f s: %.*s (|f| - g %.3f m/s^2, limit %.2f; spread %.3f m/s^2, "
        "limit %.2f; mean rate %.2f deg/s, limit %.1f)",
        span_s, static_cast<int>(w.reason.size()), w.reason.data(), w.force_error_mps2,
        limits.max_force_error_mps2, w.force_spread_mps2, limits.max_force_spread_mps2,
        w.mean_angular_rate_b_radps.norm() / kDeg_rad, opt.max_rate_deg_s);
    return wait("static", buf);
  }
  const estimator::Levelling level = *estimator::level_from_specific_force(w.mean_specific_force_b_mps2);
  const double accel_noise_mps2 =
      config.imu.velocity_random_walk_mps_per_sqrt_s / std::sqrt(std::max(dt_s, 1e-6));
  const double tilt_sigma_rad = estimator::levelling_sigma_rad(w, config.imu.accel_bias_repeatability_mps2,
                                                               accel_noise_mps2, limits.gravity_mps2);

  // Heading: the cooperative fit when the window holds paired epochs, else the magnetometer.
  double heading_rad = 0.0, heading_sigma_rad = 0.0;
  std::string heading_source;
  std::vector<estimator::CooperativeHeadingObs> coop_obs;
  std::map<std::string, int> pairs_per_deputy;
  for (const auto& o : in.pairs) {
    if (o.t_gps_ns < imu.front().t_gps_ns || o.t_gps_ns > imu.back().t_gps_ns) continue;
    estimator::CooperativeHeadingObs h;
    h.az_rad = o.az_rad;
    h.el_rad = o.el_rad;
    h.r_sd_ned_m = o.r_sd_ned_m;
    h.sigma_los_rad = std::sqrt(0.5 * o.cov_azel_rad2.trace());
    h.sigma_baseline_m = std::sqrt(o.cov_r_sd_ned_m2.trace() / 3.0);
    coop_obs.push_back(h);
    ++pairs_per_deputy[o.deputy_id];
  }
  std::string coop_refusal = "no paired cdgnss/baseline and vision/los epoch in the window";
  const HeadingSource choice = cfg.heading;
  const bool try_cooperative = choice == HeadingSource::automatic || choice == HeadingSource::cooperative;
  // A magnetometer the vehicle file switches off (magnetometer.use: false) gives no heading either.
  const bool try_magnetometer = config.use_magnetometer &&
                                (choice == HeadingSource::automatic || choice == HeadingSource::magnetometer);
  if (choice == HeadingSource::cooperative && coop_obs.empty())
    return wait("heading", "no heading: " + coop_refusal + " (alignment.heading cooperative)");
  if (try_cooperative && !coop_obs.empty()) {
    const estimator::HeadingFit fit =
        estimator::heading_from_cooperative(coop_obs, level, config.C_bc, config.r_sc_b_m);
    if (fit.ok) {
      // Consecutive epochs of a deputy share its correlated errors (multipath, centroid bias,
      // boresight): credit the window with one epoch per deputy, not with all of them.
      const double epochs_per_deputy =
          static_cast<double>(coop_obs.size()) / static_cast<double>(pairs_per_deputy.size());
      heading_rad = fit.heading_rad;
      heading_sigma_rad = fit.sigma_rad * std::sqrt(epochs_per_deputy);
      heading_source = "cooperative (";
      for (const auto& [d, n] : pairs_per_deputy) heading_source += d + " " + std::to_string(n) + " epochs, ";
      std::snprintf(buf, sizeof buf, "RMS misfit %.4f deg)", fit.rms_misfit_rad / kDeg_rad);
      heading_source += buf;
    } else {
      coop_refusal = "cooperative fit refused: " + std::string(fit.reason);
    }
  }
  bool have_mag_sample = false;
  for (const auto& m : in.mags)
    if (m.t_gps_ns >= imu.front().t_gps_ns && m.t_gps_ns <= imu.back().t_gps_ns) have_mag_sample = true;
  // A vehicle file's course heading: with heading `course`, or `auto` when neither the camera
  // nor a magnetometer gives one. The filter starts with the heading unknown.
  const bool course = cfg.course_allowed && (choice == HeadingSource::course ||
                                             (choice == HeadingSource::automatic && heading_source.empty() &&
                                              !(try_magnetometer && have_mag_sample)));
  if (heading_source.empty() && course) {
    heading_rad = 0.0;
    heading_sigma_rad = std::numbers::pi;
    a.course_pending = true;
    heading_source =
        "none yet: the course over ground once moving (" + coop_refusal + "; no mag sample in the window)";
  }
  if (heading_source.empty() && try_magnetometer) {
    estimator::MagneticHeadingOptions mo;
    mo.declination_rad = config.magnetic_declination_rad;
    mo.bias_sigma_rad = opt.mag_bias_sigma_deg * kDeg_rad;
    mo.tilt_sigma_rad = tilt_sigma_rad;
    std::vector<double> compass;
    double compass_sigma_sum = 0.0;
    std::vector<Eigen::Vector3d> field;
    double field_sigma_sum = 0.0;
    for (const auto& m : in.mags) {
      if (m.t_gps_ns < imu.front().t_gps_ns || m.t_gps_ns > imu.back().t_gps_ns) continue;
      if (m.has_heading) {
        compass.push_back(m.heading_rad);
        compass_sigma_sum += m.heading_sigma_rad;
      } else {
        field.push_back(m.field_b_nt);
        field_sigma_sum += m.field_sigma_nt;
      }
    }
    estimator::MagneticHeading mh;
    const char* kind = "";
    if (compass.size() >= field.size() && !compass.empty()) {
      mh = estimator::heading_from_compass(compass, compass_sigma_sum / static_cast<double>(compass.size()),
                                           mo);
      kind = "compass headings";
    } else if (!field.empty()) {
      mh = estimator::heading_from_magnetometer(field, field_sigma_sum / static_cast<double>(field.size()),
                                                level, mo);
      kind = "field vectors";
    } else {
      mh.reason = "no mag sample in the window";
    }
    if (!mh.ok)
      return wait("heading", "no heading: " + coop_refusal + "; magnetometer: " + std::string(mh.reason));
    heading_rad = mh.heading_rad;
    heading_sigma_rad = mh.sigma_rad;
    std::snprintf(buf, sizeof buf, "magnetometer (%d %s, spread %.2f deg, bias sigma %.1f deg; %s)",
                  mh.samples, kind, mh.spread_rad / kDeg_rad, opt.mag_bias_sigma_deg, coop_refusal.c_str());
    heading_source = buf;
  }
  if (heading_source.empty())  // e.g. alignment.heading cooperative and the fit refused
    return wait("heading",
                "no heading: " + coop_refusal + (try_magnetometer ? "" : "; the magnetometer is not used"));
  const auto attitude = estimator::align_static(window, lat, heading_rad);
  if (!attitude) return wait("static", "levelling failed on the window");

  // Position and velocity from the fix; the clock as the fix gives it (the filter sets its bias
  // from the first pseudorange epoch's mean residual in any case).
  estimator::NavState& x = a.x0;
  x.t_gps_ns = fix->t_gps_ns;
  x.lat_rad = lat;
  x.lon_rad = fix->lon_rad;
  x.height_m = height;
  x.q_nb = attitude->q_nb;
  estimator::InitialSigmas& sig = a.sigmas;
  sig = estimator::InitialSigmas::from_grade(config.imu);  // biases from the grade's repeatability
  sig.position_ned_m = fix->position_sigma_ned_m.value_or(Eigen::Vector3d::Constant(10.0));
  std::string velocity_source;
  if (fix->v_ned_mps && fix->v_ned_mps->allFinite()) {
    x.v_ned_mps = *fix->v_ned_mps;
    // A velocity without covariance: a Doppler velocity's 0.1 m/s or what the window's fixes spread.
    Eigen::Vector3d spread = Eigen::Vector3d::Constant(0.1);
    if (!fix->velocity_sigma_ned_mps) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& f : in.fixes) {
        if (!f.v_ned_mps || !f.v_ned_mps->allFinite()) continue;
        sum += *f.v_ned_mps;
        sq += f.v_ned_mps->cwiseAbs2();
        ++n;
      }
      if (n > 1) spread = spread.cwiseMax((sq / n - (sum / n).cwiseAbs2()).cwiseMax(0.0).cwiseSqrt());
    }
    sig.velocity_ned_mps = fix->velocity_sigma_ned_mps.value_or(spread);
    velocity_source =
        fix->velocity_sigma_ned_mps ? "fix" : "fix (no covariance: 0.1 m/s or the window's spread)";
  } else {
    x.v_ned_mps.setZero();
    sig.velocity_ned_mps.setConstant(opt.speed_sigma_mps);
    velocity_source = "none in the fix: zero with --align-speed-sigma";
  }
  x.clock_bias_m = fix->gps_clock_bias_m.value_or(0.0);
  sig.clock_bias_m = fix->gps_clock_bias_sigma_m.value_or(30.0);
  x.clock_drift_mps = std::isfinite(fix->clock_drift_mps) ? fix->clock_drift_mps : 0.0;
  sig.clock_drift_mps = 10.0;  // a TCXO within 30 ppb; learnt from the second pseudorange epoch
  sig.attitude_rad = Eigen::Vector3d(tilt_sigma_rad, tilt_sigma_rad, heading_sigma_rad);

  const Eigen::Vector3d e = estimator::euler_321_rad(x.q_nb);
  std::snprintf(buf, sizeof buf, "alignment heading %.3f deg sigma %.4f deg from %s", e.x() / kDeg_rad,
                heading_sigma_rad / kDeg_rad, heading_source.c_str());
  a.report.emplace_back(buf);
  std::snprintf(
      buf, sizeof buf,
      "alignment level pitch %.3f roll %.3f deg sigma %.3f deg from %d imu samples over %.1f s (|f| - g %.4f "
      "m/s^2, spread %.4f m/s^2, %d non-finite left out)",
      e.y() / kDeg_rad, e.z() / kDeg_rad, tilt_sigma_rad / kDeg_rad, w.samples, span_s, w.force_error_mps2,
      w.force_spread_mps2, w.non_finite);
  a.report.emplace_back(buf);
  std::snprintf(
      buf, sizeof buf,
      "alignment fix %s at t_gps %.3f s: position sigma [%.2f %.2f %.2f] m%s, velocity [%.3f %.3f %.3f] m/s "
      "sigma [%.3f %.3f %.3f] from %s",
      fix->solver.c_str(), static_cast<double>(x.t_gps_ns % 604'800'000'000'000LL) * 1e-9,
      sig.position_ned_m.x(), sig.position_ned_m.y(), sig.position_ned_m.z(),
      fix->position_sigma_ned_m ? "" : " (no covariance in the fix: 10 m)", x.v_ned_mps.x(), x.v_ned_mps.y(),
      x.v_ned_mps.z(), sig.velocity_ned_mps.x(), sig.velocity_ned_mps.y(), sig.velocity_ned_mps.z(),
      velocity_source.c_str());
  a.report.emplace_back(buf);
  if (in.wait_for_cooperation) {
    // A deputy's baselines arrive but no LOS is paired with them yet: the camera searches where
    // nav/state points it, so this coarse state is published (mode aligning) and the alignment
    // waits for every deputy heard to have a pair.
    a.coarse = true;
    a.category = coop_obs.empty() ? "cooperative" : "cooperative-partial";
    a.waiting = std::string("cdgnss/baseline of ") + (coop_obs.empty() ? "deputies" : "a deputy") +
                " arrives without a paired vision/los yet; the " +
                (coop_obs.empty() ? "magnetometer" : "cooperative") +
                " alignment so far is published as nav/state (mode aligning) for the camera's search "
                "(--align-coop-wait)";
    return a;
  }
  a.ok = true;
  return a;
}

}  // namespace coopnav::estimator_service::detail
