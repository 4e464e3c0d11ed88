// coopnav estimator: the chief's cooperative error-state EKF on the bus.
// Subscribes to its own vehicle's imu, mag and gnss/raw, to cdgnss/baseline and vision/los
// (paired per deputy and epoch into the cooperative measurement, eqs. 8-11), and publishes
// coopnav/nav/state at --rate. A second filter without cooperation runs beside it for the
// closing comparison. Its configuration is the scenario (simulation: orbits from the scenario's
// navigation file, the measurement-level pseudoranges of the simulator) or, for a real vehicle,
// --vehicle-config FILE (vehicle_config.hpp): orbits and the broadcast ionosphere from
// gnss/ephemeris, pseudoranges through gnss::code_observables (two-band ionosphere-free or
// Klobuchar, Saastamoinen troposphere), --align sensors, and the run clock of --clock (the
// system clock by default). Initial alignment (--align):
//   truth (default): the first sim/truth of the vehicle perturbed by one draw of the initial
//     covariance, as the batch runner does;
//   sensors: from the vehicle's own data only (a real vehicle has no sim/truth): levelling from
//     a sliding window of quasi-static imu samples, heading from the cooperative fit of the
//     window's paired cdgnss/baseline and vision/los (else the magnetometer), position and
//     velocity from its gnss/fix, the covariance from the alignment itself (docs/swarm.md).
//     A vehicle file may take the heading from the course over ground instead: the filter then
//     starts levelled with its heading unknown (nav/state mode aligning) and takes the course
//     once the horizontal speed has held above the file's minimum for a second.
//     sim/truth, when present, serves only the reports (alignment error, closing summary).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/estimator/alignment.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/estimator/geodesy.hpp"
#include "coopnav/gnss/code_observables.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/initial_estimate.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "raw_messages.hpp"
#include "swarm.hpp"
#include "vehicle_config.hpp"

namespace coopnav::cli {
namespace {

namespace ei = estimator::error_index;
constexpr double kLight_mps = 299792458.0;
constexpr double kOmegaEarth_radps = 7.2921151467e-5;

Eigen::Vector3d vec(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

estimator::FilterConfig filter_config(const sim::Scenario& s, bool cooperative) {
  estimator::FilterConfig c;
  c.imu = estimator::to_si(s.imu.grade);
  c.accel_bias_tau_s = s.imu.bias_correlation_time_s;
  c.gyro_bias_tau_s = s.imu.bias_correlation_time_s;
  c.C_bc = sim::camera_C_bc(s.cooperative);
  c.r_sc_b_m = s.cooperative.r_sc_b_m;
  c.elevation_mask_rad = s.gnss.elevation_mask_deg * swarm::kDeg;
  c.use_cooperative = cooperative;
  c.apply_troposphere_model = false;  // the measurement-level simulator has no atmosphere
  // Live measurements arrive after the IMU by the services' pairing waits (about a second
  // of simulated time): keep history for them.
  c.history_horizon_ns = 3'000'000'000;
  c.history_capacity = static_cast<int>(std::ceil(3.5 * s.imu.rate_hz));
  return c;
}

estimator::NavState truth_state(const v1::SimTruth& t) {
  estimator::NavState x;
  x.t_gps_ns = t.header().t_gps_ns();
  x.lat_rad = t.position().lat_rad();
  x.lon_rad = t.position().lon_rad();
  x.height_m = t.position().height_m();
  x.v_ned_mps = vec(t.v_ned_mps());
  x.q_nb = Eigen::Quaterniond(t.q_nb().w(), t.q_nb().x(), t.q_nb().y(), t.q_nb().z()).normalized();
  x.accel_bias_b_mps2 = vec(t.accel_bias_b_mps2());
  x.gyro_bias_b_radps = vec(t.gyro_bias_b_radps());
  x.clock_bias_m = t.clock_bias_m();
  x.clock_drift_mps = t.clock_drift_mps();
  return x;
}

// Satellite positions at transmission for a receiver near r_rx (light time and Sagnac).
std::vector<estimator::PseudorangeObs> pseudoranges(const v1::GnssRawEpoch& e, const gnss::NavigationData& nav,
                                                    const Eigen::Vector3d& r_rx, std::uint64_t& unusable) {
  std::vector<estimator::PseudorangeObs> out;
  constexpr double kNominalTau_s = 0.075;
  for (const auto& s : e.satellites()) {
    if (s.satellite().constellation() != v1::CONSTELLATION_GPS || s.signals_size() == 0) {
      ++unusable;
      continue;
    }
    const auto& sig = s.signals(0);
    if (!(sig.pseudorange_m() > 0.0) || !std::isfinite(sig.pseudorange_m())) {
      ++unusable;
      continue;
    }
    const int prn = static_cast<int>(s.satellite().prn());
    const auto sat = nav.satellite_state({gnss::Constellation::gps, prn},
                                         e.header().t_gps_ns() - static_cast<std::int64_t>(kNominalTau_s * 1e9));
    if (!sat) {
      ++unusable;
      continue;
    }
    double tau_s = kNominalTau_s;
    Eigen::Vector3d r_tx = sat->r_ecef_m;
    for (int it = 0; it < 3; ++it) {
      r_tx = sat->r_ecef_m + sat->v_ecef_mps * (kNominalTau_s - tau_s);
      const Eigen::Vector3d r_rot = Eigen::AngleAxisd(-kOmegaEarth_radps * tau_s, Eigen::Vector3d::UnitZ()) * r_tx;
      tau_s = (r_rot - r_rx).norm() / kLight_mps;
    }
    estimator::PseudorangeObs o;
    o.sat_id = prn;
    o.r_sat_ecef_m = r_tx;
    o.sat_clock_bias_m = (sat->clock_bias_s + sat->clock_drift_sps * (kNominalTau_s - tau_s)) * kLight_mps;
    o.pseudorange_m = sig.pseudorange_m();
    o.sigma_m = sig.pseudorange_sigma_m();
    out.push_back(o);
  }
  return out;
}

// A real receiver's epoch: the gnss library's code observables (ionosphere removed, satellite
// states at transmission) as the filter's pseudoranges; r_rx_ecef_m places the Klobuchar model.
std::vector<estimator::PseudorangeObs> measured_pseudoranges(const v1::GnssRawEpoch& m, const gnss::NavigationData& nav,
                                                             const Eigen::Vector3d& r_rx_ecef_m,
                                                             const gnss::CodeObservableOptions& options,
                                                             gnss::CodeObservableRejects& rejects, std::uint64_t& bad_epochs,
                                                             std::uint64_t& bad_satellites) {
  RawRejects raw_rejects;
  std::string why;
  const std::optional<gnss::ObservationEpoch> epoch = from_message(m, raw_rejects, &why);
  bad_satellites += raw_rejects.satellites;
  if (!epoch) {
    ++bad_epochs;
    return {};
  }
  std::vector<estimator::PseudorangeObs> out;
  for (const gnss::CodeObservable& c : gnss::code_observables(*epoch, nav, r_rx_ecef_m, options, rejects)) {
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
  return out;
}

struct ErrorAccumulator {
  Eigen::Vector3d sq_acc = Eigen::Vector3d::Zero(), sq_gyro = Eigen::Vector3d::Zero(), sq_att = Eigen::Vector3d::Zero();
  int n = 0;
  void add(const estimator::NavState& est, const estimator::NavState& truth) {
    const Eigen::Vector3d da = est.accel_bias_b_mps2 - truth.accel_bias_b_mps2;
    const Eigen::Vector3d dg = est.gyro_bias_b_radps - truth.gyro_bias_b_radps;
    const Eigen::Vector3d e_est = estimator::euler_321_rad(est.q_nb), e_true = estimator::euler_321_rad(truth.q_nb);
    Eigen::Vector3d dt;
    for (int i = 0; i < 3; ++i) dt[i] = std::remainder(e_est[i] - e_true[i], 2 * swarm::kPi) / swarm::kDeg;
    sq_acc += da.cwiseAbs2();
    sq_gyro += dg.cwiseAbs2();
    sq_att += dt.cwiseAbs2();
    ++n;
  }
  void print(const char* label) const {
    if (n == 0) {
      std::printf("estimator: summary %-6s no samples after the RMS start\n", label);
      return;
    }
    const Eigen::Vector3d a = (sq_acc / n).cwiseSqrt(), g = (sq_gyro / n).cwiseSqrt(), t = (sq_att / n).cwiseSqrt();
    std::printf(
        "estimator: summary %-6s acc bias RMS [%.2e %.2e %.2e] m/s^2  gyro bias RMS [%.2e %.2e %.2e] rad/s  att RMS [%.3f %.3f "
        "%.3f] deg  (%d samples)\n",
        label, a.x(), a.y(), a.z(), g.x(), g.y(), g.z(), t.x(), t.y(), t.z(), n);
  }
};

// A baseline and a LOS of one deputy epoch meet on the epoch's millisecond: the engine stamps
// a baseline at the deputy's measurement time (its time tag minus the receiver clock bias it
// estimates), the camera at its exposure; both lie within nanoseconds of the epoch.
std::int64_t epoch_key_ms(std::int64_t t_ns) { return (t_ns + 500'000) / 1'000'000; }

struct CoopPartial {
  std::optional<v1::CdgnssBaseline> baseline;
  std::optional<v1::VisionLos> los;
};

struct Options {
  swarm::ServiceOptions service;
  std::string vehicle_config;  // a real vehicle's configuration instead of a scenario
  std::string trajectory;      // CSV of every nav/state published
  double rate_hz = 2.0;
  double deputy_window_s = 1.0;
  bool compare = true;
  bool trace = false;
  std::string align = "truth";
  // --align sensors
  double align_window_s = 10.0;
  double align_timeout_s = 300.0;  // of run-clock time without an alignment; 0 waits for ever
  double align_max_force_error_mps2 = 0.3;
  double align_max_spread_mps2 = 0.3;
  double align_max_rate_deg_s = 2.0;
  double mag_bias_sigma_deg = 3.0;
  double align_speed_sigma_mps = 1.0;
  double align_coop_wait_s = 20.0;
};

// What never reached the filter, as two more sources of nav/state: "bus" (samples the bus
// dropped, summed over this process's topics, by reason) and "input" (valid samples the
// service refused: another vehicle's data, IMU samples out of order, unpaired halves).
struct InputCounts {
  std::uint64_t wrong_vehicle = 0, stale_imu = 0, unpaired = 0, unusable_sats = 0, invalid = 0;
  // A real vehicle's pseudoranges (gnss::code_observables) and the ephemerides they need.
  gnss::CodeObservableRejects code;
  std::uint64_t bad_ephemeris = 0, bad_raw_epoch = 0;
};

void add_reason(v1::SourceStatistics* s, const char* reason, std::uint64_t n) {
  if (n == 0) return;
  auto* rc = s->add_rejected();
  rc->set_reason(reason);
  rc->set_count(n);
}

void fill_input_sources(v1::NavState& out, const bus::Bus& bus, const InputCounts& in) {
  auto* b = out.add_sources();
  b->set_source("bus");
  bus::TopicCounters sum;
  for (const auto& c : bus.counters()) {
    sum.accepted += c.accepted;
    sum.unparsable += c.unparsable;
    sum.wrong_type += c.wrong_type;
    sum.unsupported_schema += c.unsupported_schema;
    sum.inconsistent_envelope += c.inconsistent_envelope;
    sum.from_future += c.from_future;
    sum.too_old += c.too_old;
    sum.oversized += c.oversized;
    sum.queue_overflow += c.queue_overflow;
  }
  b->set_accepted(sum.accepted);
  add_reason(b, "unparsable", sum.unparsable);
  add_reason(b, "wrong_type", sum.wrong_type);
  add_reason(b, "unsupported_schema", sum.unsupported_schema);
  add_reason(b, "inconsistent_envelope", sum.inconsistent_envelope);
  add_reason(b, "from_future", sum.from_future);
  add_reason(b, "too_old", sum.too_old);
  add_reason(b, "oversized", sum.oversized);
  add_reason(b, "queue_overflow", sum.queue_overflow);
  auto* i = out.add_sources();
  i->set_source("input");
  add_reason(i, "wrong_vehicle", in.wrong_vehicle);
  add_reason(i, "stale_imu", in.stale_imu);
  add_reason(i, "unpaired_cooperative", in.unpaired);
  add_reason(i, "unusable_satellite", in.unusable_sats);
  add_reason(i, "invalid_sample", in.invalid);
  add_reason(i, "no_ephemeris", in.code.no_ephemeris);
  add_reason(i, "no_usable_signal", in.code.no_usable_signal);
  add_reason(i, "unhealthy_satellite", in.code.unhealthy);
  add_reason(i, "bad_ephemeris", in.bad_ephemeris);
  add_reason(i, "bad_raw_epoch", in.bad_raw_epoch);
}

void fill_sources(v1::NavState& out, const estimator::CooperativeFilter& f, std::uint64_t& rejected_total) {
  rejected_total = 0;
  for (int src = 0; src < static_cast<int>(estimator::Source::count); ++src) {
    const auto& c = f.counters(static_cast<estimator::Source>(src));
    auto* s = out.add_sources();
    s->set_source(estimator::to_string(static_cast<estimator::Source>(src)));
    s->set_accepted(c.fused);
    s->set_mean_nis(c.mean_nis_per_row());
    for (int r = 1; r < static_cast<int>(estimator::Reason::count); ++r) {
      const auto n = c.rejected[static_cast<std::size_t>(r)];
      if (n == 0) continue;
      auto* rc = s->add_rejected();
      rc->set_reason(estimator::to_string(static_cast<estimator::Reason>(r)));
      rc->set_count(n);
      rejected_total += n;
    }
  }
  for (const auto& d : f.deputies()) {
    auto* s = out.add_sources();
    s->set_source("coop/" + d.deputy_id);
    s->set_accepted(d.fused);
    s->set_last_nis(d.last_nis);
    if (d.rejected > 0) {
      auto* rc = s->add_rejected();
      rc->set_reason("any");
      rc->set_count(d.rejected);
    }
  }
}

// ------------------------------------------------------------------ --align sensors

// nav/state's covariance labels, in the error-state order.
constexpr const char* kErrorStateLabels[] = {"dlat", "dlon", "dh",    "dvn",   "dve",   "dvd",        "rho_n",      "rho_e", "rho_d",
                                             "dba_x", "dba_y", "dba_z", "dbg_x", "dbg_y", "dbg_z", "clock_bias", "clock_drift"};

// What the alignment from the vehicle's own sensors decided: the initial state and covariance,
// or why it still waits (`waiting`, with a short `category` to log only its changes).
struct SensorAlignment {
  bool ok = false;
  bool coarse = false;  // x0 and sigmas hold a magnetometer alignment while it waits for cooperative pairs
  bool course_pending = false;  // levelled, heading unknown: taken from the course once moving
  std::string category, waiting;
  estimator::NavState x0;
  estimator::InitialSigmas sigmas;
  std::vector<std::string> report;  // printed once aligned
};

// Sigma of one axis of a Covariance3 (upper triangle nn ne nd ee ed dd); nullopt when absent.
std::optional<Eigen::Vector3d> diagonal_sigmas(const v1::Covariance3& c) {
  if (c.upper_size() != 6) return std::nullopt;
  const Eigen::Vector3d d(c.upper(0), c.upper(3), c.upper(5));
  if (!d.allFinite() || !(d.minCoeff() > 0.0)) return std::nullopt;
  return d.cwiseSqrt();
}

SensorAlignment align_from_sensors(const Options& opt, const estimator::FilterConfig& config,
                                   const std::deque<estimator::ImuSample>& imu, const std::deque<v1::GnssFix>& fixes,
                                   bool any_fix_seen, const std::deque<v1::MagSample>& mags,
                                   const std::deque<estimator::CooperativeObs>& pairs, bool wait_for_cooperation,
                                   HeadingSource heading_choice, bool course_allowed) {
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
  const double dt_s = span_s / std::max<std::size_t>(1, imu.size() - 1);
  if (span_s < opt.align_window_s - 1.5 * dt_s) {
    std::snprintf(buf, sizeof buf, "collecting imu: %.1f of %.1f s", span_s, opt.align_window_s);
    return wait("collecting", buf);
  }
  // The fix nearest the window's middle sets the alignment epoch: the mean specific force
  // levels to the window's mean attitude, about the attitude at its middle.
  const std::int64_t t_mid_ns = (imu.front().t_gps_ns + imu.back().t_gps_ns) / 2;
  const v1::GnssFix* fix = nullptr;
  for (const auto& f : fixes) {
    const std::int64_t t = f.header().t_gps_ns();
    if (t < imu.front().t_gps_ns || t >= imu.back().t_gps_ns) continue;
    if (fix == nullptr || std::llabs(t - t_mid_ns) < std::llabs(fix->header().t_gps_ns() - t_mid_ns)) fix = &f;
  }
  if (fix == nullptr)
    return wait("fix", any_fix_seen ? "no usable gnss/fix of this vehicle within the imu window"
                                    : "no gnss/fix of this vehicle yet (position, velocity)");
  const double lat = fix->position().lat_rad(), height = fix->position().height_m();

  estimator::StaticWindowLimits limits;
  limits.gravity_mps2 = estimator::earth::gravity_ned_mps2(lat, height).norm();
  limits.max_force_error_mps2 = opt.align_max_force_error_mps2;
  limits.max_force_spread_mps2 = opt.align_max_spread_mps2;
  limits.max_mean_rate_radps = opt.align_max_rate_deg_s * swarm::kDeg;
  const std::vector<estimator::ImuSample> window(imu.begin(), imu.end());
  const estimator::StaticWindow w = estimator::assess_static_window(window, limits);
  if (!w.ok) {
    std::snprintf(buf, sizeof buf,
                  "not quasi-static over the last %.1f s: %.*s (|f| - g %.3f m/s^2, limit %.2f; spread %.3f m/s^2, limit %.2f; "
                  "mean rate %.2f deg/s, limit %.1f)",
                  span_s, static_cast<int>(w.reason.size()), w.reason.data(), w.force_error_mps2, limits.max_force_error_mps2,
                  w.force_spread_mps2, limits.max_force_spread_mps2, w.mean_angular_rate_b_radps.norm() / swarm::kDeg,
                  opt.align_max_rate_deg_s);
    return wait("static", buf);
  }
  const estimator::Levelling level = *estimator::level_from_specific_force(w.mean_specific_force_b_mps2);
  const double accel_noise_mps2 = config.imu.velocity_random_walk_mps_per_sqrt_s / std::sqrt(std::max(dt_s, 1e-6));
  const double tilt_sigma_rad = estimator::levelling_sigma_rad(w, config.imu.accel_bias_repeatability_mps2, accel_noise_mps2,
                                                               limits.gravity_mps2);

  // Heading: the cooperative fit when the window holds paired epochs, else the magnetometer.
  double heading_rad = 0.0, heading_sigma_rad = 0.0;
  std::string heading_source;
  std::vector<estimator::CooperativeHeadingObs> coop_obs;
  std::map<std::string, int> pairs_per_deputy;
  for (const auto& o : pairs) {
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
  const bool try_cooperative = heading_choice == HeadingSource::automatic || heading_choice == HeadingSource::cooperative;
  // A magnetometer the vehicle file switches off (magnetometer.use: false) gives no heading either.
  const bool try_magnetometer = config.use_magnetometer &&
                                (heading_choice == HeadingSource::automatic || heading_choice == HeadingSource::magnetometer);
  if (heading_choice == HeadingSource::cooperative && coop_obs.empty())
    return wait("heading", "no heading: " + coop_refusal + " (alignment.heading cooperative)");
  if (try_cooperative && !coop_obs.empty()) {
    const estimator::HeadingFit fit = estimator::heading_from_cooperative(coop_obs, level, config.C_bc, config.r_sc_b_m);
    if (fit.ok) {
      // Consecutive epochs of a deputy share its correlated errors (multipath, centroid bias,
      // boresight): credit the window with one epoch per deputy, not with all of them.
      const double epochs_per_deputy = static_cast<double>(coop_obs.size()) / static_cast<double>(pairs_per_deputy.size());
      heading_rad = fit.heading_rad;
      heading_sigma_rad = fit.sigma_rad * std::sqrt(epochs_per_deputy);
      heading_source = "cooperative (";
      for (const auto& [d, n] : pairs_per_deputy) heading_source += d + " " + std::to_string(n) + " epochs, ";
      std::snprintf(buf, sizeof buf, "RMS misfit %.4f deg)", fit.rms_misfit_rad / swarm::kDeg);
      heading_source += buf;
    } else {
      coop_refusal = "cooperative fit refused: " + std::string(fit.reason);
    }
  }
  bool have_mag_sample = false;
  for (const auto& m : mags)
    if (m.header().t_gps_ns() >= imu.front().t_gps_ns && m.header().t_gps_ns() <= imu.back().t_gps_ns) have_mag_sample = true;
  // A vehicle file's course heading: with heading `course`, or `auto` when neither the camera
  // nor a magnetometer gives one. The filter starts with the heading unknown.
  const bool course = course_allowed && (heading_choice == HeadingSource::course ||
                                         (heading_choice == HeadingSource::automatic && heading_source.empty() &&
                                          !(try_magnetometer && have_mag_sample)));
  if (heading_source.empty() && course) {
    heading_rad = 0.0;
    heading_sigma_rad = swarm::kPi;
    a.course_pending = true;
    heading_source = "none yet: the course over ground once moving (" + coop_refusal + "; no mag sample in the window)";
  }
  if (heading_source.empty() && try_magnetometer) {
    estimator::MagneticHeadingOptions mo;
    mo.declination_rad = config.magnetic_declination_rad;
    mo.bias_sigma_rad = opt.mag_bias_sigma_deg * swarm::kDeg;
    mo.tilt_sigma_rad = tilt_sigma_rad;
    std::vector<double> compass;
    double compass_sigma_sum = 0.0;
    std::vector<Eigen::Vector3d> field;
    double field_sigma_sum = 0.0;
    for (const auto& m : mags) {
      if (m.header().t_gps_ns() < imu.front().t_gps_ns || m.header().t_gps_ns() > imu.back().t_gps_ns) continue;
      if (m.has_heading()) {
        compass.push_back(m.magnetic_heading_rad());
        compass_sigma_sum += m.magnetic_heading_sigma_rad();
      } else {
        field.push_back(vec(m.field_b_nt()));
        const auto sig = diagonal_sigmas(m.field_cov_nt2());
        field_sigma_sum += sig ? sig->mean() : 0.0;
      }
    }
    estimator::MagneticHeading mh;
    const char* kind = "";
    if (compass.size() >= field.size() && !compass.empty()) {
      mh = estimator::heading_from_compass(compass, compass_sigma_sum / static_cast<double>(compass.size()), mo);
      kind = "compass headings";
    } else if (!field.empty()) {
      mh = estimator::heading_from_magnetometer(field, field_sigma_sum / static_cast<double>(field.size()), level, mo);
      kind = "field vectors";
    } else {
      mh.reason = "no mag sample in the window";
    }
    if (!mh.ok)
      return wait("heading", "no heading: " + coop_refusal + "; magnetometer: " + std::string(mh.reason));
    heading_rad = mh.heading_rad;
    heading_sigma_rad = mh.sigma_rad;
    std::snprintf(buf, sizeof buf, "magnetometer (%d %s, spread %.2f deg, bias sigma %.1f deg; %s)", mh.samples, kind,
                  mh.spread_rad / swarm::kDeg, opt.mag_bias_sigma_deg, coop_refusal.c_str());
    heading_source = buf;
  }
  if (heading_source.empty())  // e.g. alignment.heading cooperative and the fit refused
    return wait("heading", "no heading: " + coop_refusal + (try_magnetometer ? "" : "; the magnetometer is not used"));
  const auto attitude = estimator::align_static(window, lat, heading_rad);
  if (!attitude) return wait("static", "levelling failed on the window");

  // Position and velocity from the fix; the clock as the fix gives it (the filter sets its bias
  // from the first pseudorange epoch's mean residual in any case).
  estimator::NavState& x = a.x0;
  x.t_gps_ns = fix->header().t_gps_ns();
  x.lat_rad = lat;
  x.lon_rad = fix->position().lon_rad();
  x.height_m = height;
  x.q_nb = attitude->q_nb;
  estimator::InitialSigmas& sig = a.sigmas;
  sig = estimator::InitialSigmas::from_grade(config.imu);  // biases from the grade's repeatability
  const auto pos_sigma = diagonal_sigmas(fix->position_cov_ned_m2());
  sig.position_ned_m = pos_sigma.value_or(Eigen::Vector3d::Constant(10.0));
  std::string velocity_source;
  if (fix->has_v_ned_mps() && vec(fix->v_ned_mps()).allFinite()) {
    x.v_ned_mps = vec(fix->v_ned_mps());
    const auto vel_sigma = diagonal_sigmas(fix->velocity_cov_ned_m2ps2());
    // A velocity without covariance: a Doppler velocity's 0.1 m/s or what the window's fixes spread.
    Eigen::Vector3d spread = Eigen::Vector3d::Constant(0.1);
    if (!vel_sigma) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& f : fixes)
        if (f.has_v_ned_mps() && vec(f.v_ned_mps()).allFinite()) sum += vec(f.v_ned_mps()), sq += vec(f.v_ned_mps()).cwiseAbs2(), ++n;
      if (n > 1) spread = spread.cwiseMax((sq / n - (sum / n).cwiseAbs2()).cwiseMax(0.0).cwiseSqrt());
    }
    sig.velocity_ned_mps = vel_sigma.value_or(spread);
    velocity_source = vel_sigma ? "fix" : "fix (no covariance: 0.1 m/s or the window's spread)";
  } else {
    x.v_ned_mps.setZero();
    sig.velocity_ned_mps.setConstant(opt.align_speed_sigma_mps);
    velocity_source = "none in the fix: zero with --align-speed-sigma";
  }
  double clock_sigma_m = 30.0;
  for (const auto& c : fix->clocks()) {
    if (c.constellation() != v1::CONSTELLATION_GPS || !std::isfinite(c.bias_m())) continue;
    x.clock_bias_m = c.bias_m();
    if (c.bias_sigma_m() > 0.0 && std::isfinite(c.bias_sigma_m())) clock_sigma_m = c.bias_sigma_m();
  }
  x.clock_drift_mps = std::isfinite(fix->clock_drift_mps()) ? fix->clock_drift_mps() : 0.0;
  sig.clock_bias_m = clock_sigma_m;
  sig.clock_drift_mps = 10.0;  // a TCXO within 30 ppb; learnt from the second pseudorange epoch
  sig.attitude_rad = Eigen::Vector3d(tilt_sigma_rad, tilt_sigma_rad, heading_sigma_rad);

  const Eigen::Vector3d e = estimator::euler_321_rad(x.q_nb);
  std::snprintf(buf, sizeof buf, "estimator: alignment heading %.3f deg sigma %.4f deg from %s", e.x() / swarm::kDeg,
                heading_sigma_rad / swarm::kDeg, heading_source.c_str());
  a.report.emplace_back(buf);
  std::snprintf(buf, sizeof buf,
                "estimator: alignment level pitch %.3f roll %.3f deg sigma %.3f deg from %d imu samples over %.1f s (|f| - g %.4f "
                "m/s^2, spread %.4f m/s^2, %d non-finite left out)",
                e.y() / swarm::kDeg, e.z() / swarm::kDeg, tilt_sigma_rad / swarm::kDeg, w.samples, span_s, w.force_error_mps2,
                w.force_spread_mps2, w.non_finite);
  a.report.emplace_back(buf);
  std::snprintf(buf, sizeof buf,
                "estimator: alignment fix %s at t_gps %.3f s: position sigma [%.2f %.2f %.2f] m%s, velocity [%.3f %.3f %.3f] m/s "
                "sigma [%.3f %.3f %.3f] from %s",
                fix->solver().c_str(), static_cast<double>(x.t_gps_ns % 604'800'000'000'000LL) * 1e-9, sig.position_ned_m.x(),
                sig.position_ned_m.y(), sig.position_ned_m.z(), pos_sigma ? "" : " (no covariance in the fix: 10 m)",
                x.v_ned_mps.x(), x.v_ned_mps.y(), x.v_ned_mps.z(), sig.velocity_ned_mps.x(), sig.velocity_ned_mps.y(),
                sig.velocity_ned_mps.z(), velocity_source.c_str());
  a.report.emplace_back(buf);
  if (wait_for_cooperation) {
    // A deputy's baselines arrive but no LOS is paired with them yet: the camera searches where
    // nav/state points it, so this coarse state is published (mode aligning) and the alignment
    // waits for every deputy heard to have a pair.
    a.coarse = true;
    a.category = coop_obs.empty() ? "cooperative" : "cooperative-partial";
    a.waiting = std::string("cdgnss/baseline of ") + (coop_obs.empty() ? "deputies" : "a deputy") +
                " arrives without a paired vision/los yet; the " + (coop_obs.empty() ? "magnetometer" : "cooperative") +
                " alignment so far is published as nav/state (mode aligning) for the camera's search (--align-coop-wait)";
    return a;
  }
  a.ok = true;
  return a;
}

// The coarse alignment as nav/state (mode aligning): attitude and covariance for the camera's search.
void fill_aligning_nav(v1::NavState& out, const estimator::NavState& x, const estimator::InitialSigmas& sig, std::int64_t t_ns) {
  out.Clear();
  out.mutable_header()->set_t_gps_ns(t_ns);
  out.mutable_header()->set_source("estimator");
  out.set_mode(v1::NAV_MODE_ALIGNING);
  out.mutable_position()->set_lat_rad(x.lat_rad);
  out.mutable_position()->set_lon_rad(x.lon_rad);
  out.mutable_position()->set_height_m(x.height_m);
  out.mutable_v_ned_mps()->set_x(x.v_ned_mps.x());
  out.mutable_v_ned_mps()->set_y(x.v_ned_mps.y());
  out.mutable_v_ned_mps()->set_z(x.v_ned_mps.z());
  out.mutable_q_nb()->set_w(x.q_nb.w());
  out.mutable_q_nb()->set_x(x.q_nb.x());
  out.mutable_q_nb()->set_y(x.q_nb.y());
  out.mutable_q_nb()->set_z(x.q_nb.z());
  const Eigen::Vector3d e = estimator::euler_321_rad(x.q_nb);
  out.mutable_attitude()->set_heading_rad(e.x());
  out.mutable_attitude()->set_pitch_rad(e.y());
  out.mutable_attitude()->set_roll_rad(e.z());
  auto* cov = out.mutable_error_covariance();
  cov->set_rows(static_cast<std::uint32_t>(estimator::kErrorStateDim));
  cov->set_cols(1);
  const auto r = estimator::earth::radii_of_curvature(x.lat_rad);
  const double sigmas[] = {sig.position_ned_m.x() / (r.meridian_m + x.height_m),
                           sig.position_ned_m.y() / ((r.transverse_m + x.height_m) * std::cos(x.lat_rad)),
                           sig.position_ned_m.z(), sig.velocity_ned_mps.x(), sig.velocity_ned_mps.y(), sig.velocity_ned_mps.z(),
                           sig.attitude_rad.x(), sig.attitude_rad.y(), sig.attitude_rad.z(), sig.accel_bias_mps2.x(),
                           sig.accel_bias_mps2.y(), sig.accel_bias_mps2.z(), sig.gyro_bias_radps.x(), sig.gyro_bias_radps.y(),
                           sig.gyro_bias_radps.z(), sig.clock_bias_m, sig.clock_drift_mps};
  static_assert(std::size(sigmas) == estimator::kErrorStateDim);
  for (double v : sigmas) cov->add_values(v * v);
  for (const char* label : kErrorStateLabels) out.add_error_state_labels(label);
  out.set_cooperation_enabled(true);
}

// What the service runs with: a scenario (simulation) or a vehicle file (a real vehicle).
struct EstimatorSetup {
  std::optional<swarm::SimContext> sim;  // scenario runs
  std::optional<VehicleConfig> vehicle;  // vehicle-file runs
  swarm::RunClock clock;
  estimator::FilterConfig coop_config, nocoop_config;
  estimator::InitialSigmas truth_sigmas;  // --align truth
  std::int64_t t0_gps_ns = 0;             // printed times count from here; 0: the first imu stamp
  std::int64_t end_gps_ns = std::numeric_limits<std::int64_t>::max();
  std::int64_t rms_from_gps_ns = 0;
  double cooperative_interval_s = 1.0;
  std::uint64_t seed = 0;
};

EstimatorSetup make_setup(const Options& opt) {
  EstimatorSetup e;
  const std::string& me = opt.service.vehicle;
  if (opt.vehicle_config.empty()) {
    e.sim = swarm::load_sim(opt.service, false);
    const sim::Scenario& s = e.sim->scenario;
    if (s.chief().id != me) throw std::runtime_error("runs on the chief '" + s.chief().id + "', not on '" + me + "'");
    e.clock = e.sim->clock;
    e.coop_config = filter_config(s, true);
    e.nocoop_config = filter_config(s, false);
    e.truth_sigmas = sim::initial_sigmas(s);
    e.t0_gps_ns = e.sim->t0_gps_ns;
    e.end_gps_ns = e.sim->gps_ns_at(s.duration_s);
    e.rms_from_gps_ns = e.sim->gps_ns_at(s.rms_from_s);
    e.cooperative_interval_s = 1.0 / s.cooperative.rate_hz;
    e.seed = e.sim->seed;
    return e;
  }
  if (!opt.service.scenario.empty()) throw std::runtime_error("--vehicle-config and --scenario exclude each other");
  if (opt.align != "sensors") throw std::runtime_error("--vehicle-config needs --align sensors (a real vehicle has no sim/truth)");
  e.vehicle = load_vehicle_config(opt.vehicle_config);
  if (e.vehicle->vehicle != me)
    throw std::runtime_error(opt.vehicle_config + " configures '" + e.vehicle->vehicle + "', not '" + me + "'");
  // The scenario's default clock has no meaning here: a real vehicle runs on the system clock.
  const std::string clock = opt.service.clock == "sim:scenario" ? "system" : opt.service.clock;
  if (clock.find("scenario") != std::string::npos) throw std::runtime_error("--clock: 'scenario' needs a scenario");
  e.clock = swarm::RunClock::parse(clock, 0);
  e.coop_config = e.vehicle->filter;
  e.nocoop_config = e.vehicle->filter;
  e.nocoop_config.use_cooperative = false;
  e.t0_gps_ns = e.clock.simulated() ? e.clock.start_gps_ns() : 0;
  if (opt.service.duration_s > 0.0 && e.t0_gps_ns > 0)
    e.end_gps_ns = e.t0_gps_ns + static_cast<std::int64_t>(opt.service.duration_s * 1e9);
  return e;
}

// The broadcast orbits and ionosphere of a real vehicle's run, from gnss/ephemeris (latched, so
// a late start gets them all): every vehicle's, the satellites being the same for all.
struct BusNavigation {
  gnss::NavigationData nav;
  std::uint64_t ephemerides = 0, ionosphere_sets = 0;
  void take(const v1::GnssEphemeris& m, std::string_view subject, std::uint64_t& bad) {
    std::string why;
    if (subject.rfind("iono/", 0) == 0) {
      const auto p = ionosphere_utc_from_message(m, &why);
      if (p && nav.set_ionosphere_utc(*p)) ++ionosphere_sets;
      else ++bad;
      return;
    }
    const auto e = from_message(m, &why);
    if (e && nav.add(*e)) ++ephemerides;
    else ++bad;
  }
};

// One trajectory row per published nav/state (--trajectory): what a user plots or scores.
class TrajectoryLog {
 public:
  explicit TrajectoryLog(const std::string& path) {
    if (path.empty()) return;
    out_.open(path);
    if (!out_) throw std::runtime_error("--trajectory: cannot write " + path);
    out_ << "t_gps_ns,mode,lat_deg,lon_deg,height_m,vn_mps,ve_mps,vd_mps,heading_deg,pitch_deg,roll_deg,"
            "sigma_n_m,sigma_e_m,sigma_d_m,sigma_heading_deg\n";
  }
  void write(const v1::NavState& m) {
    if (!out_.is_open()) return;
    const auto& c = m.error_covariance().values();
    auto sd = [&c](int i) { return i < c.size() ? std::sqrt(std::max(0.0, c[i])) : 0.0; };
    const double lat = m.position().lat_rad();
    const auto r = estimator::earth::radii_of_curvature(lat);
    const double h = m.position().height_m();
    char line[512];
    std::snprintf(line, sizeof line, "%lld,%s,%.9f,%.9f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.4f\n",
                  static_cast<long long>(m.header().t_gps_ns()), m.mode() == v1::NAV_MODE_ALIGNING ? "aligning" : "navigating",
                  lat / swarm::kDeg, m.position().lon_rad() / swarm::kDeg, h, m.v_ned_mps().x(), m.v_ned_mps().y(),
                  m.v_ned_mps().z(), m.attitude().heading_rad() / swarm::kDeg, m.attitude().pitch_rad() / swarm::kDeg,
                  m.attitude().roll_rad() / swarm::kDeg, sd(0) * (r.meridian_m + h), sd(1) * (r.transverse_m + h) * std::cos(lat),
                  sd(2), sd(8) / swarm::kDeg);
    out_ << line;
    out_.flush();
  }

 private:
  std::ofstream out_;
};

// The filter's present 1-sigma uncertainty as InitialSigmas (position in metres).
estimator::InitialSigmas sigmas_of(const estimator::NavState& x, const estimator::ErrorCovariance& P) {
  auto sd = [&P](int i) { return std::sqrt(std::max(0.0, P(i, i))); };
  const auto r = estimator::earth::radii_of_curvature(x.lat_rad);
  estimator::InitialSigmas s;
  s.position_ned_m = Eigen::Vector3d(sd(ei::kPosition) * (r.meridian_m + x.height_m),
                                     sd(ei::kPosition + 1) * (r.transverse_m + x.height_m) * std::cos(x.lat_rad),
                                     sd(ei::kPosition + 2));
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

int run_estimator(const Options& opt) {
  swarm::install_stop_handlers();
  EstimatorSetup setup = make_setup(opt);
  const std::string& me = opt.service.vehicle;
  const swarm::RunClock& clock = setup.clock;
  std::int64_t t0_ns = setup.t0_gps_ns;
  bus::Bus bus(swarm::bus_options(opt.service, clock, me));
  bus::Subscription<v1::ImuSample> imu_sub(bus, bus::topic::imu, {}, {}, 16384);
  bus::Subscription<v1::MagSample> mag_sub(bus, bus::topic::mag);
  bus::Subscription<v1::GnssRawEpoch> raw_sub(bus, bus::topic::gnss_raw);
  bus::Subscription<v1::CdgnssBaseline> baseline_sub(bus, bus::topic::cdgnss_baseline);
  bus::Subscription<v1::VisionLos> los_sub(bus, bus::topic::vision_los);
  bus::Subscription<v1::SimTruth> truth_sub(bus, bus::topic::sim_truth);
  bus::Publisher<v1::NavState> nav_pub(bus, bus::topic::nav_state);
  std::unique_ptr<bus::Subscription<v1::GnssEphemeris>> eph_sub;
  BusNavigation bus_nav;
  if (setup.vehicle) eph_sub = std::make_unique<bus::Subscription<v1::GnssEphemeris>>(bus, bus::topic::gnss_ephemeris);
  TrajectoryLog trajectory(opt.trajectory);
  std::printf("estimator: %s on %s domain %d, clock %s, %s\n", me.c_str(), opt.service.dds.c_str(), opt.service.domain,
              clock.spec().c_str(),
              setup.vehicle ? ("vehicle file " + opt.vehicle_config + ", orbits from gnss/ephemeris").c_str()
                            : ("scenario " + setup.sim->scenario.source_file).c_str());
  std::fflush(stdout);

  InputCounts in;
  const bool align_truth = opt.align == "truth";
  std::unique_ptr<bus::Subscription<v1::GnssFix>> fix_sub;
  if (!align_truth) fix_sub = std::make_unique<bus::Subscription<v1::GnssFix>>(bus, bus::topic::gnss_fix);
  const estimator::FilterConfig& coop_config = setup.coop_config;
  estimator::CooperativeFilter coop(coop_config), nocoop(setup.nocoop_config);
  const estimator::InitialSigmas& sig = setup.truth_sigmas;
  const HeadingSource heading_choice = setup.vehicle ? setup.vehicle->heading : HeadingSource::automatic;
  // A vehicle file's course heading: from when the horizontal speed first held above its minimum.
  bool course_pending = false;
  std::int64_t moving_since_ns = 0;
  // --align sensors: the sliding window and what it waits for.
  std::deque<estimator::ImuSample> imu_window;
  std::deque<v1::GnssFix> fixes;
  bool any_fix = false;
  SensorAlignment alignment;
  std::string logged_category;
  std::int64_t align_started_ns = 0, last_wait_log_ns = 0, next_attempt_ns = 0, coarse_since_ns = 0, next_coarse_publish_ns = 0;
  std::map<std::string, int> invalid_notes;
  auto note_invalid = [&](const std::string& topic, std::int64_t t_ns, const char* what) {
    ++in.invalid;
    int& n = invalid_notes[topic];
    if (++n > 5) return;
    std::printf("estimator: aligning: %s sample at t=%.3f s %s, left out (counted as invalid_sample)%s\n", topic.c_str(),
                static_cast<double>(t_ns - t0_ns) * 1e-9, what, n == 5 ? "; no more of these are printed" : "");
    std::fflush(stdout);
  };
  std::vector<estimator::ImuSample> samples;
  if (!align_truth)
    std::printf("estimator: aligning from sensors: imu window %.1f s, heading %s, position and velocity from gnss/fix "
                "(timeout %s)\n",
                opt.align_window_s,
                heading_choice == HeadingSource::automatic
                    ? (setup.vehicle ? "from the cooperative fit, the magnetometer or the course over ground"
                                     : "from the cooperative fit or the magnetometer")
                    : (std::string("from ") + to_string(heading_choice)).c_str(),
                opt.align_timeout_s > 0 ? (std::to_string(static_cast<int>(opt.align_timeout_s)) + " s").c_str() : "none");
  bool initialized = false;
  std::int64_t init_ns = 0;
  std::map<std::int64_t, estimator::NavState> truth;  // by stamp, for the closing summary
  std::deque<v1::GnssRawEpoch> raws;
  std::deque<v1::MagSample> mags;
  std::map<std::pair<std::int64_t, std::string>, CoopPartial> partial;
  std::deque<estimator::CooperativeObs> coop_ready;
  std::vector<v1::ImuSample> imu_batch;
  std::uint64_t published = 0, realignments = 0;
  const std::int64_t publish_dt_ns = static_cast<std::int64_t>(1e9 / opt.rate_hz);
  std::int64_t next_publish_ns = 0;
  std::int64_t end_ns = setup.end_gps_ns;
  const std::int64_t rms_from_ns = setup.rms_from_gps_ns;
  ErrorAccumulator acc_coop, acc_nocoop;
  std::int64_t last_imu_ns = 0;
  std::int64_t last_progress_ns = clock.now_gps_ns();
  v1::NavState out;

  while (!swarm::stop_requested()) {
    const std::int64_t now_ns = clock.now_gps_ns();
    if (end_ns != std::numeric_limits<std::int64_t>::max() && now_ns > end_ns + 3'000'000'000) break;
    if (eph_sub) {
      while (auto m = eph_sub->take()) bus_nav.take(m->message, m->subject, in.bad_ephemeris);
    }
    while (auto t = truth_sub.take()) {
      if (t->vehicle != me) continue;
      truth[t->message.header().t_gps_ns()] = truth_state(t->message);
      while (truth.size() > 20000) truth.erase(truth.begin());
    }
    if (!initialized && align_truth) {
      if (truth.empty()) {
        while (imu_sub.take()) ++in.stale_imu;
        swarm::nap_ms(5);
        continue;
      }
      const estimator::NavState x0 = sim::perturbed_initial_estimate(truth.rbegin()->second, sig, setup.seed);
      coop.initialize(x0, sig);
      nocoop.initialize(x0, sig);
      init_ns = x0.t_gps_ns;
      last_imu_ns = init_ns;
      next_publish_ns = (init_ns / publish_dt_ns + 1) * publish_dt_ns;
      initialized = true;
      std::printf("estimator: aligned at t=%.2f s from sim/truth\n", static_cast<double>(init_ns - t0_ns) * 1e-9);
      std::fflush(stdout);
    }
    while (auto r = raw_sub.take()) {
      // Every deputy publishes gnss/raw for the chief's CDGNSS engine: normal swarm traffic
      // that is not for this filter, so it is skipped, not counted as rejected.
      if (r->vehicle == me) raws.push_back(std::move(r->message));
    }
    while (auto m = mag_sub.take()) {
      if (m->vehicle != me) ++in.wrong_vehicle;
      else mags.push_back(std::move(m->message));
    }
    auto complete = [&](const std::pair<std::int64_t, std::string>& key) {
      auto it = partial.find(key);
      if (it == partial.end() || !it->second.baseline || !it->second.los) return;
      const auto& b = *it->second.baseline;
      const auto& l = *it->second.los;
      estimator::CooperativeObs o;
      o.deputy_id = key.second;
      o.t_gps_ns = b.header().t_gps_ns();  // the engine's measurement time (the LOS is on the same epoch)
      o.az_rad = l.azimuth_rad();
      o.el_rad = l.elevation_rad();
      const auto& ca = l.azel_cov_rad2().upper();
      if (ca.size() == 3) o.cov_azel_rad2 << ca[0], ca[1], ca[1], ca[2];
      o.r_sd_ned_m = vec(b.r_sd_ned_m());
      const auto& cb = b.r_sd_cov_ned_m2().upper();
      if (cb.size() == 6) o.cov_r_sd_ned_m2 << cb[0], cb[1], cb[2], cb[1], cb[3], cb[4], cb[2], cb[4], cb[5];
      coop_ready.push_back(o);
      partial.erase(it);
    };
    while (auto b = baseline_sub.take()) {
      if (b->vehicle != me) {
        ++in.wrong_vehicle;
        continue;
      }
      const auto key = std::make_pair(epoch_key_ms(b->message.header().t_gps_ns()), b->message.deputy());
      partial[key].baseline = std::move(b->message);
      complete(key);
    }
    while (auto l = los_sub.take()) {
      if (l->vehicle != me) {
        ++in.wrong_vehicle;
        continue;
      }
      const auto key = std::make_pair(epoch_key_ms(l->message.header().t_gps_ns()), l->message.deputy());
      partial[key].los = std::move(l->message);
      complete(key);
    }
    // Halves that found no partner within the filter's history are counted and dropped.
    while (!partial.empty() && partial.begin()->first.first * 1'000'000 < last_imu_ns - 3'000'000'000) {
      ++in.unpaired;
      partial.erase(partial.begin());
    }

    imu_batch.clear();
    while (auto m = imu_sub.take()) {
      if (m->vehicle != me) ++in.wrong_vehicle;
      else imu_batch.push_back(std::move(m->message));
    }
    std::sort(imu_batch.begin(), imu_batch.end(),
              [](const auto& a, const auto& b) { return a.header().t_gps_ns() < b.header().t_gps_ns(); });
    samples.clear();
    if (t0_ns == 0 && !imu_batch.empty()) {  // a live vehicle's run starts here
      t0_ns = imu_batch.front().header().t_gps_ns();
      if (opt.service.duration_s > 0.0) end_ns = t0_ns + static_cast<std::int64_t>(opt.service.duration_s * 1e9);
    }
    for (const auto& m : imu_batch) {
      estimator::ImuSample sample;
      sample.t_gps_ns = m.header().t_gps_ns();
      sample.specific_force_b_mps2 = vec(m.rates().specific_force_b_mps2());
      sample.angular_rate_b_radps = vec(m.rates().angular_rate_b_radps());
      samples.push_back(sample);
    }
    if (!initialized) {  // --align sensors
      // The timeout counts from the run's start (a simulated clock runs before it during the lead).
      if (align_started_ns == 0 && now_ns >= t0_ns) align_started_ns = now_ns;
      while (auto f = fix_sub->take()) {
        if (f->vehicle != me) continue;  // every vehicle's receiver publishes gnss/fix: not for this filter
        any_fix = true;
        const auto& p = f->message.position();
        if (!std::isfinite(p.lat_rad()) || !std::isfinite(p.lon_rad()) || !std::isfinite(p.height_m()) ||
            std::abs(p.lat_rad()) > swarm::kPi / 2)
          note_invalid("gnss/fix", f->message.header().t_gps_ns(), "with a non-finite or impossible position");
        else if (f->message.status() == v1::FIX_STATUS_NONE)
          note_invalid("gnss/fix", f->message.header().t_gps_ns(), "without a solution (status none)");
        else
          fixes.push_back(std::move(f->message));
      }
      for (const auto& x : samples) {
        if (!x.specific_force_b_mps2.allFinite() || !x.angular_rate_b_radps.allFinite()) {
          note_invalid("imu", x.t_gps_ns, "non-finite");
          continue;
        }
        if (!imu_window.empty() && x.t_gps_ns <= imu_window.back().t_gps_ns) {
          ++in.stale_imu;
          continue;
        }
        imu_window.push_back(x);
      }
      samples.clear();
      // The window slides: what falls out of it never reaches the filter (stale_imu).
      const std::int64_t window_ns = static_cast<std::int64_t>(opt.align_window_s * 1e9);
      while (!imu_window.empty() && imu_window.front().t_gps_ns < imu_window.back().t_gps_ns - window_ns) {
        imu_window.pop_front();
        ++in.stale_imu;
      }
      if (!imu_window.empty()) {
        last_imu_ns = imu_window.back().t_gps_ns;
        const std::int64_t from_ns = imu_window.front().t_gps_ns;
        while (!fixes.empty() && fixes.front().header().t_gps_ns() < from_ns) fixes.pop_front();
        while (!raws.empty() && raws.front().header().t_gps_ns() < from_ns) raws.pop_front();
        std::sort(coop_ready.begin(), coop_ready.end(), [](const auto& a, const auto& b) { return a.t_gps_ns < b.t_gps_ns; });
        while (!coop_ready.empty() && coop_ready.front().t_gps_ns < from_ns) coop_ready.pop_front();
        std::deque<v1::MagSample> kept;
        for (auto& g : mags) {
          if (g.header().t_gps_ns() < from_ns) continue;
          const bool finite = g.has_heading() ? std::isfinite(g.magnetic_heading_rad()) && std::isfinite(g.magnetic_heading_sigma_rad())
                                              : vec(g.field_b_nt()).allFinite();
          if (!finite) note_invalid("mag", g.header().t_gps_ns(), "non-finite");
          else kept.push_back(std::move(g));
        }
        mags.swap(kept);
      }
      if (last_imu_ns >= next_attempt_ns || imu_window.empty()) {
        next_attempt_ns = last_imu_ns + 500'000'000;  // every 0.5 s of sample time
        // Deputies are there when their baselines arrive in the window (paired or not).
        // The alignment waits (within --align-coop-wait) until every deputy heard has a paired
        // epoch in the window: each one adds geometry to the cooperative heading fit.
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
        // --align-coop-wait 0: no wait, so no coarse nav/state either (the camera then has no
        // attitude before the alignment, and the heading comes from the magnetometer).
        const bool within_coop_wait =
            opt.align_coop_wait_s > 0.0 &&
            (coarse_since_ns == 0 || static_cast<double>(now_ns - coarse_since_ns) * 1e-9 < opt.align_coop_wait_s);
        alignment = align_from_sensors(opt, coop_config, imu_window, fixes, any_fix, mags, coop_ready,
                                       pairs_missing && within_coop_wait, heading_choice, setup.vehicle.has_value());
        if (alignment.coarse && coarse_since_ns == 0) coarse_since_ns = now_ns;
      }
      if (alignment.coarse && !imu_window.empty() && imu_window.back().t_gps_ns >= next_coarse_publish_ns) {
        next_coarse_publish_ns = (imu_window.back().t_gps_ns / publish_dt_ns + 1) * publish_dt_ns;
        fill_aligning_nav(out, alignment.x0, alignment.sigmas, imu_window.back().t_gps_ns);
        if (nav_pub.publish(out) == bus::PublishResult::ok) ++published;
        trajectory.write(out);
      }
      if (!alignment.ok) {
        if (alignment.category != logged_category || now_ns - last_wait_log_ns > 5'000'000'000) {
          logged_category = alignment.category;
          last_wait_log_ns = now_ns;
          std::printf("estimator: aligning from sensors: waiting: %s\n", alignment.waiting.c_str());
          std::fflush(stdout);
        }
        if (opt.align_timeout_s > 0 && align_started_ns > 0 &&
            static_cast<double>(now_ns - align_started_ns) * 1e-9 > opt.align_timeout_s) {
          std::fprintf(stderr, "estimator: alignment from sensors timed out after %.0f s: %s\n", opt.align_timeout_s,
                       alignment.waiting.c_str());
          return 3;
        }
        swarm::nap_ms(5);
        continue;
      }
      const estimator::NavState& x0 = alignment.x0;
      coop.initialize(x0, alignment.sigmas);
      nocoop.initialize(x0, alignment.sigmas);
      course_pending = alignment.course_pending;
      init_ns = x0.t_gps_ns;
      // The window after the alignment epoch is propagated now; before it, it never reaches the filter.
      for (const auto& x : imu_window) {
        if (x.t_gps_ns > init_ns) samples.push_back(x);
        else ++in.stale_imu;
      }
      imu_window.clear();
      last_imu_ns = init_ns;
      next_publish_ns = (init_ns / publish_dt_ns + 1) * publish_dt_ns;
      initialized = true;
      std::printf("estimator: aligned at t=%.2f s from sensors after %.1f s of waiting\n",
                  static_cast<double>(init_ns - t0_ns) * 1e-9, static_cast<double>(now_ns - align_started_ns) * 1e-9);
      for (const auto& l : alignment.report) std::printf("%s\n", l.c_str());
      // sim/truth, when there is one, only says how good the alignment was.
      const auto t = truth.lower_bound(init_ns - 60'000'000);
      if (t != truth.end() && std::llabs(t->first - init_ns) <= 60'000'000) {
        const Eigen::Vector3d e_est = estimator::euler_321_rad(x0.q_nb), e_true = estimator::euler_321_rad(t->second.q_nb);
        Eigen::Vector3d d;
        for (int i = 0; i < 3; ++i) d[i] = std::remainder(e_est[i] - e_true[i], 2 * swarm::kPi) / swarm::kDeg;
        const auto dx = estimator::error_between(t->second, x0);
        const auto r = estimator::earth::radii_of_curvature(x0.lat_rad);
        const Eigen::Vector3d dp(dx(ei::kPosition) * (r.meridian_m + x0.height_m),
                                 dx(ei::kPosition + 1) * (r.transverse_m + x0.height_m) * std::cos(x0.lat_rad), dx(ei::kPosition + 2));
        std::printf("estimator: alignment error against sim/truth (not used to align): heading %.4f deg (%.2f sigma), pitch "
                    "%.4f deg, roll %.4f deg, position %.2f m, velocity %.3f m/s\n",
                    d.x(), std::abs(d.x()) / (alignment.sigmas.attitude_rad.z() / swarm::kDeg), d.y(), d.z(), dp.norm(),
                    (t->second.v_ned_mps - x0.v_ned_mps).norm());
      }
      std::fflush(stdout);
    }
    for (const auto& sample : samples) {
      const std::int64_t t_ns = sample.t_gps_ns;
      if (t_ns <= last_imu_ns) {
        ++in.stale_imu;
        continue;
      }
      const estimator::UpdateOutcome propagated = coop.propagate(sample);
      if (!propagated.fused && propagated.reason == estimator::Reason::imu_gap) {
        // A gap the filter cannot bridge (FilterConfig::max_imu_interval_ns): the process stalled
        // or the IMU stream stopped, and the samples in between are gone (too old on the bus).
        // Propagating over it would be a guess; the filter aligns again as at the start.
        ++realignments;
        std::printf("estimator: IMU gap of %.1f s at t=%.2f s, beyond the filter's %.1f s: aligning again (%s)\n",
                    static_cast<double>(t_ns - coop.state().t_gps_ns) * 1e-9, static_cast<double>(t_ns - t0_ns) * 1e-9,
                    static_cast<double>(coop_config.max_imu_interval_ns) * 1e-9, align_truth ? "from sim/truth" : "from sensors");
        std::fflush(stdout);
        initialized = false;
        course_pending = false;
        moving_since_ns = 0;
        alignment = SensorAlignment{};
        logged_category.clear();
        coarse_since_ns = next_attempt_ns = 0;
        align_started_ns = now_ns;
        imu_window.clear();
        for (const auto& rest : samples)
          if (rest.t_gps_ns >= t_ns) imu_window.push_back(rest);  // the next alignment window starts here
        if (align_truth) imu_window.clear();
        break;
      }
      if (opt.compare) nocoop.propagate(sample);
      last_imu_ns = t_ns;

      while (!raws.empty() && raws.front().header().t_gps_ns() <= t_ns) {
        const auto& st = coop.state();
        const Eigen::Vector3d r_rx = estimator::geodesy::geodetic_to_ecef(st.lat_rad, st.lon_rad, st.height_m);
        const auto prs =
            setup.sim ? pseudoranges(raws.front(), *setup.sim->nav, r_rx, in.unusable_sats)
                      : measured_pseudoranges(raws.front(), bus_nav.nav, r_rx, setup.vehicle->code, in.code,
                                              in.bad_raw_epoch, in.unusable_sats);
        const std::int64_t te = raws.front().header().t_gps_ns();
        if (te > init_ns) {
          coop.update_pseudoranges(te, prs);
          if (opt.compare) nocoop.update_pseudoranges(te, prs);
        }
        raws.pop_front();
      }
      if (course_pending) {
        // The heading from where the vehicle goes, once its speed has held for a second.
        const estimator::NavState& st = coop.state();
        if (st.v_ned_mps.head<2>().norm() < setup.vehicle->course_min_speed_mps) moving_since_ns = 0;
        else if (moving_since_ns == 0) moving_since_ns = t_ns;
        if (moving_since_ns > 0 && t_ns - moving_since_ns >= 1'000'000'000) {
          const estimator::ErrorCovariance& P = coop.covariance();
          const estimator::CourseHeading ch = estimator::heading_from_course(
              st.v_ned_mps, P.block<2, 2>(ei::kVelocity, ei::kVelocity), setup.vehicle->course_min_speed_mps,
              setup.vehicle->course_heading_sigma_rad);
          if (ch.ok) {
            estimator::NavState x = st;
            const Eigen::Vector3d e = estimator::euler_321_rad(st.q_nb);
            x.q_nb = estimator::q_nb_from_euler_321(ch.heading_rad, e.y(), e.z());
            estimator::InitialSigmas sg = sigmas_of(st, P);
            sg.attitude_rad.z() = ch.sigma_rad;
            coop.initialize(x, sg);
            nocoop.initialize(x, sg);
            init_ns = x.t_gps_ns;  // measurements stamped before it are outside the new filter's history
            course_pending = false;
            std::printf("estimator: heading from the course over ground at t=%.2f s: %.2f deg, sigma %.2f deg (speed %.2f m/s, "
                        "the filter's heading was %.2f deg)\n",
                        static_cast<double>(t_ns - t0_ns) * 1e-9, ch.heading_rad / swarm::kDeg, ch.sigma_rad / swarm::kDeg,
                        ch.speed_mps, e.x() / swarm::kDeg);
            std::fflush(stdout);
          }
        }
      }
      while (!mags.empty() && mags.front().header().t_gps_ns() <= t_ns) {
        const auto& g = mags.front();
        if (g.has_heading() && g.header().t_gps_ns() > init_ns) {
          coop.update_magnetometer_heading(g.header().t_gps_ns(), g.magnetic_heading_rad(), g.magnetic_heading_sigma_rad());
          if (opt.compare) nocoop.update_magnetometer_heading(g.header().t_gps_ns(), g.magnetic_heading_rad(), g.magnetic_heading_sigma_rad());
        }
        mags.pop_front();
      }
      // Cooperative pairs are older than the IMU by the pairing waits: applied at their own stamp.
      std::sort(coop_ready.begin(), coop_ready.end(), [](const auto& a, const auto& b) { return a.t_gps_ns < b.t_gps_ns; });
      while (!coop_ready.empty() && coop_ready.front().t_gps_ns <= t_ns) {
        if (coop_ready.front().t_gps_ns > init_ns) {
          const auto outcome = coop.update_cooperative(coop_ready.front());
          if (opt.trace && outcome.fused)
            std::printf("trace fused %s %lld %lld\n", coop_ready.front().deputy_id.c_str(),
                        static_cast<long long>(epoch_key_ms(coop_ready.front().t_gps_ns)),
                        static_cast<long long>(swarm::unix_now_ns()));
        }
        coop_ready.pop_front();
      }

      if (t_ns >= next_publish_ns) {
        next_publish_ns += publish_dt_ns;
        const auto& x = coop.state();
        const auto& P = coop.covariance();
        out.Clear();
        out.mutable_header()->set_t_gps_ns(t_ns);
        out.mutable_header()->set_source("estimator");
        out.set_mode(course_pending ? v1::NAV_MODE_ALIGNING : v1::NAV_MODE_NAVIGATING);
        out.mutable_position()->set_lat_rad(x.lat_rad);
        out.mutable_position()->set_lon_rad(x.lon_rad);
        out.mutable_position()->set_height_m(x.height_m);
        auto set = [](v1::Vector3* v, const Eigen::Vector3d& e) {
          v->set_x(e.x());
          v->set_y(e.y());
          v->set_z(e.z());
        };
        set(out.mutable_v_ned_mps(), x.v_ned_mps);
        out.mutable_q_nb()->set_w(x.q_nb.w());
        out.mutable_q_nb()->set_x(x.q_nb.x());
        out.mutable_q_nb()->set_y(x.q_nb.y());
        out.mutable_q_nb()->set_z(x.q_nb.z());
        const Eigen::Vector3d e = estimator::euler_321_rad(x.q_nb);
        out.mutable_attitude()->set_heading_rad(e.x());
        out.mutable_attitude()->set_pitch_rad(e.y());
        out.mutable_attitude()->set_roll_rad(e.z());
        set(out.mutable_accel_bias_b_mps2(), x.accel_bias_b_mps2);
        set(out.mutable_gyro_bias_b_radps(), x.gyro_bias_b_radps);
        out.set_clock_bias_m(x.clock_bias_m);
        out.set_clock_drift_mps(x.clock_drift_mps);
        // The covariance diagonal (rows x 1); labels in the error-state order.
        auto* cov = out.mutable_error_covariance();
        cov->set_rows(static_cast<std::uint32_t>(P.rows()));
        cov->set_cols(1);
        for (int i = 0; i < P.rows(); ++i) cov->add_values(P(i, i));
        for (const char* label : kErrorStateLabels) out.add_error_state_labels(label);
        std::uint64_t rejected = 0;
        fill_sources(out, coop, rejected);
        fill_input_sources(out, bus, in);
        for (const auto& d : coop.deputies()) {
          if (d.last_fused_t_gps_ns > 0 &&
              static_cast<double>(t_ns - d.last_fused_t_gps_ns) * 1e-9 <= opt.deputy_window_s + setup.cooperative_interval_s)
            out.add_deputies_used(d.deputy_id);
        }
        out.set_cooperation_enabled(true);
        out.set_imu_samples(coop.counters(estimator::Source::imu).fused);
        out.set_rejected_measurements(rejected);
        if (nav_pub.publish(out) == bus::PublishResult::ok) ++published;
        trajectory.write(out);
        // The closing summary: errors against truth at the publication epochs.
        auto it = truth.lower_bound(t_ns - 60'000'000);
        if (it != truth.end() && std::llabs(it->first - t_ns) <= 60'000'000 && t_ns >= rms_from_ns) {
          acc_coop.add(coop.state(), it->second);
          if (opt.compare) acc_nocoop.add(nocoop.state(), it->second);
        }
      }
    }
    if (now_ns - last_progress_ns > static_cast<std::int64_t>(10e9)) {
      last_progress_ns = now_ns;
      std::printf("estimator: t=%.1f s, %llu nav/state, deputies in filter %zu\n",
                  static_cast<double>(last_imu_ns - t0_ns) * 1e-9, static_cast<unsigned long long>(published),
                  coop.deputies().size());
      std::fflush(stdout);
    }
    if (opt.trace) std::fflush(stdout);
    swarm::nap_ms(opt.trace ? 1 : 3);
  }
  if (!initialized && !align_truth) {
    std::fprintf(stderr, "estimator: not aligned by the end of the run: %s\n", alignment.waiting.c_str());
    return 3;
  }
  std::printf("estimator: done: %llu nav/state published, %llu alignments after an IMU gap; rejected before fusing: %llu "
              "wrong vehicle, %llu stale IMU, %llu unpaired cooperative halves, %llu unusable satellites, %llu invalid samples\n",
              static_cast<unsigned long long>(published), static_cast<unsigned long long>(realignments),
              static_cast<unsigned long long>(in.wrong_vehicle),
              static_cast<unsigned long long>(in.stale_imu), static_cast<unsigned long long>(in.unpaired),
              static_cast<unsigned long long>(in.unusable_sats), static_cast<unsigned long long>(in.invalid));
  if (setup.vehicle) {
    const auto& pr = coop.counters(estimator::Source::pseudorange);
    std::printf("estimator: gnss: %llu ephemerides and %llu ionosphere sets from gnss/ephemeris (%llu refused); satellites "
                "without an ephemeris %llu, without a usable signal %llu, unhealthy %llu, of constellations not used %llu; %llu raw epochs "
                "refused; pseudorange epochs fused %llu, rejected %llu, mean NIS/row %.2f\n",
                static_cast<unsigned long long>(bus_nav.ephemerides), static_cast<unsigned long long>(bus_nav.ionosphere_sets),
                static_cast<unsigned long long>(in.bad_ephemeris), static_cast<unsigned long long>(in.code.no_ephemeris),
                static_cast<unsigned long long>(in.code.no_usable_signal),
                static_cast<unsigned long long>(in.code.unhealthy),
                static_cast<unsigned long long>(in.code.constellation_not_used),
                static_cast<unsigned long long>(in.bad_raw_epoch), static_cast<unsigned long long>(pr.fused),
                static_cast<unsigned long long>(pr.rejected_total()), pr.mean_nis_per_row());
    if (course_pending) std::printf("estimator: the heading never came from the course: the vehicle did not move fast enough\n");
  }
  for (const auto& d : coop.deputies())
    std::printf("estimator: deputy %s fused %llu rejected %llu\n", d.deputy_id.c_str(), static_cast<unsigned long long>(d.fused),
                static_cast<unsigned long long>(d.rejected));
  acc_coop.print("coop");
  if (opt.compare) acc_nocoop.print("nocoop");
  return 0;
}

}  // namespace

void add_estimator_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("estimator", "the chief's cooperative filter: imu, mag, gnss/raw, cdgnss/baseline, vision/los -> nav/state");
  swarm::add_service_options(*cmd, opt->service);
  cmd->get_option("--scenario")->required(false);  // a vehicle file replaces it
  cmd->add_option("--vehicle-config", opt->vehicle_config,
                  "a real vehicle's configuration (deploy/vehicles/*.yaml) instead of a scenario: orbits from gnss/ephemeris, "
                  "measured pseudoranges, --align sensors, the system clock unless --clock says otherwise")
      ->check(CLI::ExistingFile);
  cmd->add_option("--trajectory", opt->trajectory, "write every published nav/state as a CSV row to this file");
  cmd->add_option("--rate", opt->rate_hz, "nav/state rate, Hz of simulated time")->check(CLI::Range(0.1, 200.0));
  cmd->add_option("--deputy-window", opt->deputy_window_s, "a deputy counts as used when fused within this many seconds")
      ->check(CLI::Range(0.1, 60.0));
  cmd->add_flag("--trace", opt->trace, "print 'trace fused ID EPOCH_MS WALL_NS' per fused cooperative epoch (latency benchmark)");
  cmd->add_flag("!--no-compare", opt->compare, "do not run the non-cooperative filter beside it");
  cmd->add_option("--align", opt->align,
                  "initial alignment: truth (the first sim/truth, perturbed as the batch runner does) or sensors (the "
                  "vehicle's own imu, gnss/fix, mag and cooperative pairs; what a real vehicle needs)")
      ->check(CLI::IsMember({"truth", "sensors"}));
  cmd->add_option("--align-window", opt->align_window_s, "sensors: quasi-static imu window, s of sample time")
      ->check(CLI::Range(0.5, 600.0));
  cmd->add_option("--align-timeout", opt->align_timeout_s,
                  "sensors: give up (exit 3) after this many s of run-clock time without an alignment; 0 waits for ever")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--align-max-accel", opt->align_max_force_error_mps2,
                  "sensors: refuse a window whose mean specific-force norm is further than this from g, m/s^2")
      ->check(CLI::Range(0.001, 5.0));
  cmd->add_option("--align-max-spread", opt->align_max_spread_mps2,
                  "sensors: refuse a window whose specific force spreads (RMS about its mean) beyond this, m/s^2")
      ->check(CLI::Range(0.001, 10.0));
  cmd->add_option("--align-max-rate", opt->align_max_rate_deg_s, "sensors: refuse a window whose mean angular rate exceeds this, deg/s")
      ->check(CLI::Range(0.01, 90.0));
  cmd->add_option("--mag-bias-sigma", opt->mag_bias_sigma_deg,
                  "sensors: 1-sigma heading bias of the magnetometer (hard/soft iron), deg, added to a magnetometer heading")
      ->check(CLI::Range(0.0, 90.0));
  cmd->add_option("--align-speed-sigma", opt->align_speed_sigma_mps,
                  "sensors: velocity sigma when the fix has no velocity (it starts at zero), m/s")
      ->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--align-coop-wait", opt->align_coop_wait_s,
                  "sensors: while deputies' baselines arrive, wait this many s of run-clock time for paired LOS (the "
                  "cooperative heading) before aligning from the magnetometer")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        if (opt->service.scenario.empty() && opt->vehicle_config.empty()) {
          std::fprintf(stderr, "estimator: needs --scenario (simulation) or --vehicle-config (a real vehicle)\n");
          return 2;
        }
        return run_estimator(*opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "estimator: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
