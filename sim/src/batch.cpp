#include "coopnav/sim/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "cdgnss_chain.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/sim/camera_chain.hpp"
#include "coopnav/sim/chief_estimator.hpp"
#include "coopnav/sim/initial_estimate.hpp"
#include "coopnav/sim/sensors.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;
namespace ei = estimator::error_index;

std::int64_t to_ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

// Heading/pitch/roll errors and their sigmas from rho: rho rotated into the heading frame
// is (roll, pitch, heading) error to first order for near-level flight.
struct AttitudeErrors {
  Eigen::Vector3d err_deg, sigma_deg;
};

AttitudeErrors attitude_errors(const estimator::NavState& est, const TruthState& x,
                               const estimator::ErrorCovariance& P) {
  const Eigen::Vector3d e_est = estimator::euler_321_rad(est.q_nb);
  AttitudeErrors a;
  for (int i = 0; i < 3; ++i) a.err_deg[i] = core::wrap_pi(e_est[i] - x.euler_321_rad[i]) / kDeg_rad;
  const double psi = x.euler_321_rad.x();
  Eigen::Matrix3d J;  // rows: heading, pitch, roll; columns rho n, e, d
  J << 0, 0, 1, -std::sin(psi), std::cos(psi), 0, std::cos(psi), std::sin(psi), 0;
  const Eigen::Matrix3d S = J * P.block<3, 3>(ei::kAttitude, ei::kAttitude) * J.transpose();
  a.sigma_deg = S.diagonal().cwiseSqrt() / kDeg_rad;
  return a;
}

struct Accumulator {
  Eigen::Vector3d sum_sq_acc = Eigen::Vector3d::Zero(), sum_sq_gyro = Eigen::Vector3d::Zero(),
                  sum_sq_att = Eigen::Vector3d::Zero();
  FilterErrors e;
  int n = 0;
  void add(const SeriesRow& r) {
    const Eigen::Vector3d da = (r.acc_bias_est - r.acc_bias_true).cwiseAbs();
    const Eigen::Vector3d dg = (r.gyro_bias_est - r.gyro_bias_true).cwiseAbs();
    const Eigen::Vector3d dt = r.att_err_deg.cwiseAbs();
    sum_sq_acc += da.cwiseProduct(da);
    sum_sq_gyro += dg.cwiseProduct(dg);
    sum_sq_att += dt.cwiseProduct(dt);
    e.acc_bias_mps2.max = e.acc_bias_mps2.max.cwiseMax(da);
    e.gyro_bias_radps.max = e.gyro_bias_radps.max.cwiseMax(dg);
    e.att_deg.max = e.att_deg.max.cwiseMax(dt);
    ++n;
  }
  void finish() {
    if (n == 0) {  // no sample from rms_from_s on (a run too short): the statistics are undefined
      const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
      e.acc_bias_mps2 = e.gyro_bias_radps = e.att_deg = ErrorStats{nan, nan};
      return;
    }
    e.acc_bias_mps2.rms = (sum_sq_acc / n).cwiseSqrt();
    e.gyro_bias_radps.rms = (sum_sq_gyro / n).cwiseSqrt();
    e.att_deg.rms = (sum_sq_att / n).cwiseSqrt();
  }
};

void copy_counters(const estimator::CooperativeFilter& f, FilterErrors& e) {
  const auto& c = f.counters(estimator::Source::cooperative);
  const auto& p = f.counters(estimator::Source::pseudorange);
  const auto& m = f.counters(estimator::Source::magnetometer);
  e.cooperative_fused = c.fused;
  e.cooperative_rejected = c.rejected_total();
  e.pseudorange_fused = p.fused;
  e.pseudorange_rejected = p.rejected_total();
  e.magnetometer_fused = m.fused;
  e.magnetometer_rejected = m.rejected_total();
  for (int src = 0; src < static_cast<int>(estimator::Source::count); ++src) {
    const auto& counters = f.counters(static_cast<estimator::Source>(src));
    for (int reason = 1; reason < static_cast<int>(estimator::Reason::count); ++reason) {
      if (counters.rejected[static_cast<std::size_t>(reason)] == 0) continue;
      e.rejected_by_reason[std::string(estimator::to_string(static_cast<estimator::Source>(src))) + "/" +
                           estimator::to_string(static_cast<estimator::Reason>(reason))] +=
          counters.rejected[static_cast<std::size_t>(reason)];
    }
  }
}

}  // namespace

estimator::FilterConfig filter_config(const Scenario& s, bool cooperative) {
  estimator::FilterConfig c;
  c.imu = estimator::to_si(s.imu.grade);
  c.accel_bias_tau_s = s.imu.bias_correlation_time_s;
  c.gyro_bias_tau_s = s.imu.bias_correlation_time_s;
  c.C_bc = camera_C_bc(s.cooperative);
  c.r_sc_b_m = s.cooperative.r_sc_b_m;
  c.elevation_mask_rad = s.gnss.elevation_mask_deg * kDeg_rad;
  c.use_cooperative = cooperative;
  c.inflate_correlated_cooperative_errors = s.filter.inflate_correlated_cooperative_errors;
  c.cooperative_interval_s = 1.0 / s.cooperative.rate_hz;
  c.apply_troposphere_model = false;  // the measurement-level simulator has no atmosphere
  return c;
}

namespace {

Scenario as_run(const Scenario& scenario, const RunOptions& opt) {
  Scenario s = scenario;
  if (opt.duration_s > 0.0) {
    s.duration_s = std::min(s.duration_s, opt.duration_s);
    s.rms_from_s = std::min(s.rms_from_s, 0.2 * s.duration_s);
  }
  return s;
}

// NIS of the updates a source fused since the last call.
struct NisSince {
  double sum = 0.0;
  std::uint64_t rows = 0;
  void take(const estimator::SourceCounters& c, double& nis, int& rows_out) {
    nis = c.nis_sum - sum;
    rows_out = static_cast<int>(c.nis_rows - rows);
    sum = c.nis_sum;
    rows = c.nis_rows;
  }
};

}  // namespace

RunResult run_once(const Scenario& scenario, const gnss::NavigationData& nav, std::uint64_t seed,
                   const RunOptions& opt) {
  const Scenario s = as_run(scenario, opt);
  SensorStreams data = simulate_chief_sensors(s, nav, seed);
  CdgnssChainStats chain;
  if (opt.fidelity != Fidelity::measurement) chain = apply_cdgnss_chain(s, nav, seed, data);
  std::unique_ptr<CameraChain> camera;
  if (opt.fidelity == Fidelity::full) camera = std::make_unique<CameraChain>(s, seed);
  const std::int64_t t0_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  const VehicleSpec& chief = s.chief();

  // The estimator service's core, as the live chief runs it (sim/chief_estimator.hpp), with and
  // without cooperation, fed each input when the scenario delivers it.
  ChiefEstimatorInputs in;
  in.nav = std::shared_ptr<const gnss::NavigationData>(std::shared_ptr<const void>(), &nav);
  in.true_clock_bias_m0 = data.true_receiver_clock_bias_m0;
  in.seed = seed;
  estimator_service::EstimatorCore coop_core(chief_core_config(s, in));
  in.cooperative = false;
  estimator_service::EstimatorCore nocoop_core(chief_core_config(s, in));
  estimator_service::EstimatorCore* cores[2] = {&coop_core, &nocoop_core};
  const estimator::CooperativeFilter* filters[2] = {&coop_core.filter(), &nocoop_core.filter()};
  const std::string& me = chief.id;

  RunResult result;
  result.seed = seed;
  Accumulator acc[2];
  NisSince nis_coop[2], nis_gnss[2];
  const double mag_sigma = s.magnetometer.filter_sigma_deg * kDeg_rad;
  const double record_dt = 1.0 / opt.series_rate_hz;
  double next_record = record_dt;
  std::size_t i_mag = 0, i_gnss = 0, i_coop = 0;
  estimator_service::SimulatedEpoch epoch;
  epoch.satellites.reserve(40);

  for (const ImuMeasurement& m : data.imu) {
    estimator::ImuSample sample;
    sample.t_gps_ns = t0_ns + to_ns(m.t_s);
    sample.specific_force_b_mps2 = m.specific_force_b_mps2;
    sample.angular_rate_b_radps = m.angular_rate_b_radps;
    for (auto* c : cores) c->add_imu(me, sample);
    const double t_now = m.t_s + 1e-9;

    for (; i_gnss < data.gnss.size() && data.gnss[i_gnss].t_s <= t_now; ++i_gnss) {
      epoch.t_gps_ns = t0_ns + to_ns(data.gnss[i_gnss].t_s);
      epoch.satellites.clear();
      for (const Pseudorange& p : data.gnss[i_gnss].satellites)
        epoch.satellites.push_back({p.prn, p.pseudorange_m, s.gnss.pseudorange_sigma_m});
      for (auto* c : cores) c->add_simulated_epoch(me, epoch);
    }
    for (; i_mag < data.heading.size() && data.heading[i_mag].t_s <= t_now; ++i_mag) {
      estimator_service::MagInput g;
      g.t_gps_ns = t0_ns + to_ns(data.heading[i_mag].t_s);
      g.has_heading = true;
      g.heading_rad = data.heading[i_mag].heading_rad;
      g.heading_sigma_rad = mag_sigma;
      for (auto* c : cores) c->add_mag(me, g);
    }
    for (; i_coop < data.cooperative.size() && data.cooperative[i_coop].delivered_t_s <= t_now; ++i_coop) {
      CooperativeMeasurement c = data.cooperative[i_coop];
      if (camera &&
          !camera->measure(c, coop_core.filter().state().q_nb,
                           coop_core.filter().covariance().block<3, 3>(ei::kAttitude, ei::kAttitude)))
        continue;  // not detected in the rendered frame
      const std::int64_t t_ns = t0_ns + to_ns(c.t_s);
      coop_core.add_baseline(me, {c.deputy_id, t_ns, c.r_sd_ned_m, c.cov_r_sd_ned_m2});
      coop_core.add_los(me, {c.deputy_id, t_ns, c.az_rad, c.el_rad, c.cov_azel_rad2});
      // the non-cooperative filter never sees deputies
    }
    for (int k = 0; k < 2; ++k) {
      auto nav_out = cores[k]->step(sample.t_gps_ns);
      if (k == 0 && opt.record_nav)
        result.coop_nav.insert(result.coop_nav.end(), std::make_move_iterator(nav_out.begin()),
                               std::make_move_iterator(nav_out.end()));
    }

    if (m.t_s + 1e-9 >= next_record) {
      next_record += record_dt;
      const TruthState x = truth_at(*chief.path, s.origin, m.t_s);
      for (int k = 0; k < 2; ++k) {
        const estimator::NavState& est = filters[k]->state();
        const estimator::ErrorCovariance& P = filters[k]->covariance();
        SeriesRow r;
        r.t_s = m.t_s;
        r.acc_bias_est = est.accel_bias_b_mps2;
        r.acc_bias_true = m.true_accel_bias_b_mps2;
        r.acc_bias_sigma = P.diagonal().segment<3>(ei::kAccelBias).cwiseSqrt();
        r.gyro_bias_est = est.gyro_bias_b_radps;
        r.gyro_bias_true = m.true_gyro_bias_b_radps;
        r.gyro_bias_sigma = P.diagonal().segment<3>(ei::kGyroBias).cwiseSqrt();
        const AttitudeErrors a = attitude_errors(est, x, P);
        r.att_err_deg = a.err_deg;
        r.att_sigma_deg = a.sigma_deg;
        if (m.t_s >= s.rms_from_s) acc[k].add(r);
        (k == 0 ? result.coop_series : result.nocoop_series).push_back(r);
        ConsistencySample c;
        c.t_s = m.t_s;
        Eigen::Matrix<double, 6, 1> e_bias;
        e_bias << r.acc_bias_true - r.acc_bias_est, r.gyro_bias_true - r.gyro_bias_est;
        c.nees_bias = nees(e_bias, P.block<6, 6>(ei::kAccelBias, ei::kAccelBias));
        const Eigen::Vector3d rho =
            estimator::error_between(to_nav_state(x, sample.t_gps_ns), est).segment<3>(ei::kAttitude);
        c.nees_attitude = nees(rho, P.block<3, 3>(ei::kAttitude, ei::kAttitude));
        nis_coop[k].take(filters[k]->counters(estimator::Source::cooperative), c.nis_cooperative,
                         c.rows_cooperative);
        nis_gnss[k].take(filters[k]->counters(estimator::Source::pseudorange), c.nis_gnss, c.rows_gnss);
        (k == 0 ? result.coop_consistency : result.nocoop_consistency).push_back(c);
        services::TrajectorySample ts;
        ts.t_gps_ns = est.t_gps_ns;
        ts.mode = cores[k]->phase() == estimator_service::Phase::navigating
                      ? services::TrajectoryMode::navigating
                      : services::TrajectoryMode::aligning;
        ts.position = {est.lat_rad, est.lon_rad, est.height_m};
        ts.v_ned_mps = est.v_ned_mps;
        ts.q_nb = est.q_nb;
        services::set_covariance_from_error_state(ts, P.block<6, 6>(ei::kPosition, ei::kPosition));
        ts.heading_sigma_rad = std::sqrt(std::max(0.0, P(ei::kAttitude + 2, ei::kAttitude + 2)));
        (k == 0 ? result.coop_trajectory : result.nocoop_trajectory).push_back(ts);
      }
      services::TrajectorySample tt;
      tt.t_gps_ns = t0_ns + to_ns(m.t_s);
      tt.position = {x.lat_rad, x.lon_rad, x.height_m};
      tt.v_ned_mps = x.v_ned_mps;
      tt.q_nb = x.q_nb;
      result.truth_trajectory.push_back(tt);
    }
  }
  for (int k = 0; k < 2; ++k) {
    acc[k].finish();
    copy_counters(*filters[k], acc[k].e);
    // NEES over biases and attitude at the end of the run.
    const auto& rows = k == 0 ? result.coop_series : result.nocoop_series;
    if (!rows.empty()) {
      const estimator::ErrorCovariance& P = filters[k]->covariance();
      Eigen::Matrix<double, 6, 1> e;
      e << rows.back().acc_bias_true - rows.back().acc_bias_est,
          rows.back().gyro_bias_true - rows.back().gyro_bias_est;
      const Eigen::Matrix<double, 6, 6> Pb = P.block<6, 6>(ei::kAccelBias, ei::kAccelBias);
      acc[k].e.final_nees = e.dot(Pb.ldlt().solve(e));
    } else {
      acc[k].e.final_nees = std::numeric_limits<double>::quiet_NaN();
    }
  }
  result.coop = acc[0].e;
  result.nocoop = acc[1].e;
  result.coop.cdgnss_fixed = chain.fixed;
  result.coop.cdgnss_float = chain.floating;
  result.coop.cdgnss_dropped = chain.dropped;
  if (camera) {
    const CameraChainStats& c = camera->stats();
    result.coop.camera_frames = c.frames;
    result.coop.camera_measured = c.measured;
    result.coop.camera_missed = c.missed;
    if (c.measured > 0) {
      const double n = static_cast<double>(c.measured);
      result.coop.camera_pixel_rms_px = std::sqrt(c.sum_sq_pixel_err_px2 / n);
      result.coop.camera_pixel_nees = c.sum_nees_px / n;
      result.coop.camera_los_rms_deg = std::sqrt(c.sum_sq_los_err_rad2 / (2 * n)) / kDeg_rad;
    }
  }
  return result;
}

namespace {

void accumulate(const std::vector<FilterErrors>& runs, Aggregate& out) {
  const double n = static_cast<double>(runs.size());
  if (runs.empty()) return;
  auto mean_std = [&](auto get, Eigen::Vector3d& mean, Eigen::Vector3d& spread) {
    mean.setZero();
    for (const auto& r : runs) mean += get(r);
    mean /= n;
    Eigen::Vector3d var = Eigen::Vector3d::Zero();
    for (const auto& r : runs) var += (get(r) - mean).cwiseAbs2();
    spread = runs.size() > 1 ? Eigen::Vector3d((var / (n - 1)).cwiseSqrt()) : Eigen::Vector3d::Zero();
  };
  mean_std([](const FilterErrors& e) { return e.acc_bias_mps2.rms; }, out.mean.acc_bias_mps2.rms,
           out.spread.acc_bias_mps2.rms);
  mean_std([](const FilterErrors& e) { return e.acc_bias_mps2.max; }, out.mean.acc_bias_mps2.max,
           out.spread.acc_bias_mps2.max);
  mean_std([](const FilterErrors& e) { return e.gyro_bias_radps.rms; }, out.mean.gyro_bias_radps.rms,
           out.spread.gyro_bias_radps.rms);
  mean_std([](const FilterErrors& e) { return e.gyro_bias_radps.max; }, out.mean.gyro_bias_radps.max,
           out.spread.gyro_bias_radps.max);
  mean_std([](const FilterErrors& e) { return e.att_deg.rms; }, out.mean.att_deg.rms, out.spread.att_deg.rms);
  mean_std([](const FilterErrors& e) { return e.att_deg.max; }, out.mean.att_deg.max, out.spread.att_deg.max);
  double nees = 0;
  for (const auto& r : runs) {
    nees += r.final_nees;
    out.mean.cooperative_fused += r.cooperative_fused;
    out.mean.cooperative_rejected += r.cooperative_rejected;
    out.mean.pseudorange_fused += r.pseudorange_fused;
    out.mean.pseudorange_rejected += r.pseudorange_rejected;
    out.mean.magnetometer_fused += r.magnetometer_fused;
    out.mean.magnetometer_rejected += r.magnetometer_rejected;
    out.mean.cdgnss_fixed += r.cdgnss_fixed;
    out.mean.cdgnss_float += r.cdgnss_float;
    out.mean.cdgnss_dropped += r.cdgnss_dropped;
    out.mean.camera_frames += r.camera_frames;
    out.mean.camera_measured += r.camera_measured;
    out.mean.camera_missed += r.camera_missed;
    out.mean.camera_pixel_rms_px += r.camera_pixel_rms_px / n;
    out.mean.camera_pixel_nees += r.camera_pixel_nees / n;
    out.mean.camera_los_rms_deg += r.camera_los_rms_deg / n;
    for (const auto& [key, count] : r.rejected_by_reason) out.mean.rejected_by_reason[key] += count;
  }
  out.mean.final_nees = nees / n;
}

}  // namespace

const char* to_string(Fidelity f) {
  switch (f) {
    case Fidelity::measurement:
      return "measurement";
    case Fidelity::cdgnss:
      return "cdgnss";
    case Fidelity::full:
      return "full";
  }
  return "unknown";
}

MonteCarloResult run_monte_carlo(const Scenario& s, const gnss::NavigationData& nav, int runs,
                                 const RunOptions& opt, int threads,
                                 const std::function<void(int, int)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  MonteCarloResult mc;
  mc.runs.resize(static_cast<std::size_t>(std::max(runs, 0)));
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, std::max(runs, 1));
  std::atomic<int> next{0}, done{0};
  auto worker = [&] {
    for (int i = next++; i < runs; i = next++) {
      mc.runs[static_cast<std::size_t>(i)] = run_once(s, nav, s.seed + static_cast<std::uint64_t>(i), opt);
      const int d = ++done;
      if (progress) progress(d, runs);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  std::vector<FilterErrors> coop, nocoop;
  for (const auto& r : mc.runs) {
    coop.push_back(r.coop);
    nocoop.push_back(r.nocoop);
  }
  accumulate(coop, mc.coop);
  accumulate(nocoop, mc.nocoop);
  std::vector<const std::vector<ConsistencySample>*> coop_c, nocoop_c;
  for (const auto& r : mc.runs) {
    coop_c.push_back(&r.coop_consistency);
    nocoop_c.push_back(&r.nocoop_consistency);
  }
  const double from_s = as_run(s, opt).rms_from_s;
  mc.coop.consistency = summarize_consistency(coop_c, from_s);
  mc.nocoop.consistency = summarize_consistency(nocoop_c, from_s);
  mc.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return mc;
}

}  // namespace coopnav::sim
