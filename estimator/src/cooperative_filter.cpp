#include "coopnav/estimator/cooperative_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "coopnav/core/earth.hpp"
#include "coopnav/estimator/chi_square.hpp"
#include "coopnav/estimator/error_dynamics.hpp"
#include "coopnav/estimator/magnetometer_model.hpp"
#include "coopnav/estimator/mechanization.hpp"
#include "coopnav/estimator/non_holonomic_model.hpp"
#include "coopnav/estimator/zero_velocity_model.hpp"
#include "covariance_update.hpp"
#include "error_dynamics_blocks.hpp"

namespace coopnav::estimator {

namespace {
constexpr double kNsToS = 1e-9;
// Sub-step used to bridge an IMU gap, so that Phi = I + F dt stays a good approximation.
constexpr std::int64_t kGapSubStepNs = 10'000'000;

// One IMU epoch of the history. The filter's covariance lives here: the latest epoch's P is the
// current one, propagation writes the next epoch's P directly, updates change it in place.
struct Epoch {
  std::int64_t seq = -1;
  NavState x;
  ErrorCovariance P = ErrorCovariance::Identity();
  ImuSample imu;                  // the sample that produced this epoch
  Eigen::Vector3d w_corrected_b;  // bias-corrected angular rate held over the step
};

// A fused measurement, kept so it can be re-applied when an older one is inserted.
struct LoggedMeasurement {
  std::int64_t epoch_seq = -1;
  Source source = Source::imu;
  std::int64_t t_gps_ns = 0;
  double value = 0.0, sigma = 0.0;  // magnetometer heading / sigma, ZUPT sigma
  CooperativeObs cooperative;
  PositionVelocityObs position_velocity;
  int pseudorange_slot = -1;
};

struct PseudorangeEpochLog {
  int count = 0;
  std::array<PseudorangeObs, kMaxSatellites> obs;
};
}  // namespace

struct CooperativeFilter::Impl {
  FilterConfig cfg;
  bool initialized = false;
  bool clock_initialized = false;
  NavState x;
  ErrorCovariance* P_cur = nullptr;  // into the ring: the current epoch's covariance
  Eigen::Vector3d w_corrected_b = Eigen::Vector3d::Zero();
  ImuSample last_imu;  // latest accepted raw sample (kept across initialize)
  bool has_last_imu = false;
  std::array<double, kMaxPseudorangeRows + 1> gate{};
  std::array<SourceCounters, static_cast<int>(Source::count)> counters{};
  std::vector<DeputyStats> deputies;
  std::vector<std::string> used_last_epoch;
  std::int64_t used_epoch_seq = -1;

  std::vector<Epoch> ring;
  std::int64_t newest_seq = -1;
  std::int64_t oldest_seq = 0;
  std::vector<LoggedMeasurement> log;
  std::int64_t log_next = 0;  // total logged; slot = index % capacity
  std::vector<PseudorangeEpochLog> pr_log;
  std::int64_t pr_log_next = 0;
  bool replaying = false;

  // Scratch (no allocation on the update path).
  PseudorangeEpochLog pr_scratch;
  PseudorangeMeasurement pr_meas;
  std::array<PseudorangeRowInfo, kMaxPseudorangeRows> pr_info{};
  PositionVelocityMeasurement pv_meas;
  ReducedUpdate<Eigen::Dynamic, kMaxPseudorangeRows> pr_update;
  ReducedUpdate<Eigen::Dynamic, 6> pv_update;
  ErrorCovariance gap_scratch;
  double decay_dt = -1.0, decay_accel = 1.0, decay_gyro = 1.0;  // exp(-dt / tau) of the latest dt

  explicit Impl(const FilterConfig& c) : cfg(c) {
    for (int dof = 1; dof <= kMaxPseudorangeRows; ++dof)
      gate[dof] = chi_square_quantile(cfg.gate_probability, dof);
    ring.resize(static_cast<std::size_t>(std::max(cfg.history_capacity, 2)));
    P_cur = &ring.front().P;
    log.resize(static_cast<std::size_t>(std::max(cfg.measurement_log_capacity, 1)));
    pr_log.resize(64);
    deputies.reserve(16);
    used_last_epoch.reserve(16);
  }

  SourceCounters& counter(Source s) { return counters[static_cast<int>(s)]; }

  UpdateOutcome reject(Source s, Reason r, double nis = 0.0, int rows = 0) {
    UpdateOutcome o;
    o.reason = r;
    o.nis = nis;
    o.rows = rows;
    if (!replaying) counter(s).rejected[static_cast<int>(r)]++;
    return o;
  }

  Epoch& epoch(std::int64_t seq) {
    return ring[static_cast<std::size_t>(seq % static_cast<std::int64_t>(ring.size()))];
  }

  ErrorCovariance& P() { return *P_cur; }

  // ---- propagation -------------------------------------------------------------------------
  // Propagates x and P_cur over dt_ns into P_out (another epoch's slot), which becomes P_cur.
  void propagate_core(const ImuSample& s, std::int64_t dt_ns, ErrorCovariance& P_out) {
    const Eigen::Vector3d f = s.specific_force_b_mps2 - x.accel_bias_b_mps2;
    const Eigen::Vector3d w = s.angular_rate_b_radps - x.gyro_bias_b_radps;
    w_corrected_b = w;
    std::int64_t remaining = dt_ns;
    const ErrorCovariance* P_in = P_cur;
    while (remaining > 0) {
      const std::int64_t step_ns = remaining > cfg.max_imu_gap_ns ? kGapSubStepNs : remaining;
      const double dt = static_cast<double>(step_ns) * kNsToS;
      const LocalEarth earth_terms(x.lat_rad);
      const ErrorDynamicsBlocks F = error_dynamics_blocks(x, f, cfg, earth_terms);
      const ProcessNoiseTerms Q = process_noise_terms(x, cfg, dt, earth_terms);
      strapdown_step(x, f, w, dt, earth_terms);
      // By default the bias estimates hold: the turn-on bias (repeatability) is a random
      // constant and only the in-run part wanders (Gauss-Markov in the error state's F and Q);
      // decaying the estimate would pull a 5 mg turn-on bias away at b / tau.
      if (cfg.bias_estimates_decay) {
        if (dt != decay_dt) {
          decay_dt = dt;
          decay_accel = std::exp(-dt / cfg.accel_bias_tau_s);
          decay_gyro = std::exp(-dt / cfg.gyro_bias_tau_s);
        }
        x.accel_bias_b_mps2 *= decay_accel;
        x.gyro_bias_b_radps *= decay_gyro;
      }
      x.clock_bias_m += x.clock_drift_mps * dt;
      remaining -= step_ns;
      // P = Phi P Phi^T + Q_d with Phi = I + F dt, from F's non-zero blocks (the full product:
      // its dt^2 term is what keeps P positive semi-definite when it is thin, e.g. after a ZUPT).
      // Sub-steps of an IMU gap alternate between a scratch matrix and the destination.
      ErrorCovariance& dst = P_in == &P_out ? gap_scratch : P_out;
      propagate_covariance(F, dt, *P_in, dst);
      add_process_noise(Q, dst);
      P_in = &dst;
    }
    if (P_in != &P_out) P_out = *P_in;
    P_cur = &P_out;
    x.t_gps_ns = s.t_gps_ns;
  }

  UpdateOutcome propagate(const ImuSample& s) {
    if (!initialized) return reject(Source::imu, Reason::not_initialized);
    if (!s.specific_force_b_mps2.allFinite() || !s.angular_rate_b_radps.allFinite())
      return reject(Source::imu, Reason::non_finite_input);
    if (s.t_gps_ns <= x.t_gps_ns) return reject(Source::imu, Reason::time_backwards);
    if (s.specific_force_b_mps2.norm() > cfg.max_specific_force_mps2 ||
        s.angular_rate_b_radps.norm() > cfg.max_angular_rate_radps)
      return reject(Source::imu, Reason::absurd_value);
    const std::int64_t dt_ns = s.t_gps_ns - x.t_gps_ns;
    if (dt_ns > cfg.max_imu_interval_ns) return reject(Source::imu, Reason::imu_gap);
    Epoch& e = epoch(newest_seq + 1);
    propagate_core(s, dt_ns, e.P);
    last_imu = s;
    has_last_imu = true;
    ++newest_seq;
    e.seq = newest_seq;
    e.imu = s;
    e.w_corrected_b = w_corrected_b;
    e.x = x;
    oldest_seq = std::max<std::int64_t>(0, newest_seq - static_cast<std::int64_t>(ring.size()) + 1);
    UpdateOutcome o;
    o.fused = true;
    if (dt_ns > cfg.max_imu_gap_ns) {
      o.reason = Reason::imu_gap;
      counter(Source::imu).rejected[static_cast<int>(Reason::imu_gap)]++;
    }
    counter(Source::imu).fused++;
    return o;
  }

  // ---- the one update routine: Joseph form with a chi-square gate -------------------------
  // Bookkeeping of a gate decision: true when the measurement must be rejected.
  bool gate_rejects(Source s, double nis, int m, bool apply_gate, bool& bypassed) {
    bypassed = false;
    if (!apply_gate || !cfg.gate_enabled || nis <= gate[std::min(m, kMaxPseudorangeRows)]) return false;
    SourceCounters& c = counter(s);
    if (cfg.gate_bypass_after_rejections <= 0 || replaying ||
        c.consecutive_gate_rejections < static_cast<std::uint64_t>(cfg.gate_bypass_after_rejections)) {
      if (!replaying) c.consecutive_gate_rejections++;
      return true;
    }
    bypassed = true;
    return false;
  }

  UpdateOutcome accept(Source s, double nis, int m, bool bypassed) {
    UpdateOutcome o;
    o.fused = true;
    o.nis = nis;
    o.rows = m;
    o.gate_bypassed = bypassed;
    if (!replaying) {
      SourceCounters& c = counter(s);
      c.consecutive_gate_rejections = 0;
      c.gate_bypassed += bypassed ? 1 : 0;
      c.fused++;
      c.nis_sum += nis;
      c.nis_rows += static_cast<std::uint64_t>(m);
    }
    return o;
  }

  // ---- the one update routine: Joseph form (optimal gain) with a chi-square gate ----------
  // covariance_update.hpp: on H's non-zero columns, P - K S K^T as a rank-min(m, k) update.
  template <int R, int MaxR>
  UpdateOutcome fuse(Source s, ReducedUpdate<R, MaxR>& u,
                     const Eigen::Matrix<double, R, 1, Eigen::ColMajor, MaxR, 1>& y,
                     const Eigen::Matrix<double, R, kErrorStateDim, Eigen::RowMajor, MaxR, kErrorStateDim>& H,
                     const Eigen::Matrix<double, R, R, Eigen::ColMajor, MaxR, MaxR>& Rm,
                     bool apply_gate = true) {
    const int m = static_cast<int>(y.rows());
    if (m == 0) return reject(s, Reason::too_few_rows);
    if (!y.allFinite() || !H.allFinite() || !Rm.allFinite()) return reject(s, Reason::non_finite_input);
    ErrorCovariance& Pm = P();
    if (!u.prepare(Pm, y, H, Rm)) return reject(s, Reason::numerical_failure, 0.0, m);
    const double nis = u.nis();
    bool bypassed = false;
    if (gate_rejects(s, nis, m, apply_gate, bypassed)) return reject(s, Reason::gate_rejected, nis, m);
    if (!u.keeps_variances_positive(Pm)) return reject(s, Reason::numerical_failure, nis, m);
    const NavState x_new = inject_error(x, u.dx());
    if (!is_finite(x_new)) return reject(s, Reason::numerical_failure, nis, m);
    u.apply(Pm);
    x = x_new;
    return accept(s, nis, m, bypassed);
  }

  template <int R>
  UpdateOutcome fuse(Source s, const LinearizedMeasurement<R>& lm) {
    ReducedUpdate<R> u;
    return fuse(s, u, lm.residual, lm.H, lm.R);
  }

  // ---- measurement sources at the current state ---------------------------------------------
  UpdateOutcome apply_magnetometer(double heading, double sigma) {
    const MagnetometerMeasurement m = linearize_magnetometer_heading(x, heading, sigma, cfg);
    return fuse(Source::magnetometer, m);
  }

  UpdateOutcome apply_zero_velocity(double sigma) {
    const ZeroVelocityMeasurement m = linearize_zero_velocity(x, sigma);
    return fuse(Source::zero_velocity, m);
  }

  UpdateOutcome apply_non_holonomic(double sigma_lateral, double sigma_vertical) {
    const NonHolonomicMeasurement m = linearize_non_holonomic(x, sigma_lateral, sigma_vertical);
    return fuse(Source::non_holonomic, m);
  }

  UpdateOutcome apply_position_velocity(const PositionVelocityObs& obs) {
    linearize_position_velocity(x, w_corrected_b, obs, cfg, pv_meas);
    return fuse(Source::position_velocity, pv_update, pv_meas.residual, pv_meas.H, pv_meas.R);
  }

  UpdateOutcome apply_cooperative(const CooperativeObs& obs) {
    const CooperativeMeasurement c = linearize_cooperative(x, obs, cfg);
    if (!c.valid) return reject(Source::cooperative, Reason::bad_geometry);
    UpdateOutcome o = fuse(Source::cooperative, c.m);
    if (!replaying) note_deputy(obs.deputy_id, o);
    return o;
  }

  UpdateOutcome apply_pseudoranges(const PseudorangeEpochLog& epoch_obs) {
    const std::span<const PseudorangeObs> obs(epoch_obs.obs.data(),
                                              static_cast<std::size_t>(epoch_obs.count));
    int rows = linearize_pseudoranges(x, obs, cfg, pr_meas, pr_info);
    if (rows == 0) return reject(Source::pseudorange, Reason::too_few_rows);
    if (!clock_initialized) {
      // First epoch: the receiver clock bias is unknown to metres; start it from the mean residual.
      double sum = 0.0;
      int n = 0;
      for (int i = 0; i < rows; ++i)
        if (!pr_info[i].is_doppler) sum += pr_meas.residual(i), ++n;
      if (n > 0) x.clock_bias_m += sum / n;
      clock_initialized = true;
      rows = linearize_pseudoranges(x, obs, cfg, pr_meas, pr_info);
    }
    int excluded = 0;
    for (;;) {
      UpdateOutcome o = fuse(Source::pseudorange, pr_update, pr_meas.residual, pr_meas.H, pr_meas.R);
      o.rows_excluded = excluded;
      if (o.reason != Reason::gate_rejected || excluded >= cfg.max_pseudorange_exclusions || rows <= 5)
        return o;
      // Exclude the row with the largest normalized residual and try again.
      if (!replaying) counter(Source::pseudorange).rejected[static_cast<int>(Reason::gate_rejected)]--;
      int worst = 0;
      double worst_score = -1.0;
      for (int i = 0; i < rows; ++i) {
        const double s_ii = pr_meas.H.row(i) * P() * pr_meas.H.row(i).transpose() + pr_meas.R(i, i);
        const double score = pr_meas.residual(i) * pr_meas.residual(i) / s_ii;
        if (score > worst_score) worst_score = score, worst = i;
      }
      remove_row(worst, rows);
      --rows;
      ++excluded;
    }
  }

  void remove_row(int r, int rows) {
    for (int i = r; i + 1 < rows; ++i) {
      pr_meas.residual(i) = pr_meas.residual(i + 1);
      pr_meas.H.row(i) = pr_meas.H.row(i + 1);
      pr_info[i] = pr_info[i + 1];
    }
    for (int i = r; i + 1 < rows; ++i)
      for (int j = 0; j < rows; ++j) pr_meas.R(i, j) = pr_meas.R(i + 1, j);
    for (int j = r; j + 1 < rows; ++j)
      for (int i = 0; i + 1 < rows; ++i) pr_meas.R(i, j) = pr_meas.R(i, j + 1);
    pr_meas.residual.conservativeResize(rows - 1);
    pr_meas.H.conservativeResize(rows - 1, kErrorStateDim);
    pr_meas.R.conservativeResize(rows - 1, rows - 1);
  }

  void note_deputy(const std::string& id, const UpdateOutcome& o) {
    auto it = std::find_if(deputies.begin(), deputies.end(),
                           [&](const DeputyStats& d) { return d.deputy_id == id; });
    if (it == deputies.end()) {
      deputies.push_back(DeputyStats{id, 0, 0, 0, 0.0});
      it = deputies.end() - 1;
    }
    it->last_nis = o.nis;
    if (!o.fused) {
      it->rejected++;
      return;
    }
    it->fused++;
    it->last_fused_t_gps_ns = x.t_gps_ns;
    if (used_epoch_seq != newest_seq) {
      used_last_epoch.clear();
      used_epoch_seq = newest_seq;
    }
    if (std::find(used_last_epoch.begin(), used_last_epoch.end(), id) == used_last_epoch.end())
      used_last_epoch.push_back(id);
  }

  UpdateOutcome apply_logged(const LoggedMeasurement& m) {
    switch (m.source) {
      case Source::magnetometer:
        return apply_magnetometer(m.value, m.sigma);
      case Source::zero_velocity:
        return apply_zero_velocity(m.sigma);
      case Source::non_holonomic:
        return apply_non_holonomic(m.value, m.sigma);
      case Source::position_velocity:
        return apply_position_velocity(m.position_velocity);
      case Source::cooperative:
        return apply_cooperative(m.cooperative);
      case Source::pseudorange:
        return apply_pseudoranges(pr_log[static_cast<std::size_t>(m.pseudorange_slot)]);
      default:
        return {};
    }
  }

  // ---- applying at a stamp: now, or in the past with re-propagation ----------------------------
  template <class Apply, class Log>
  UpdateOutcome at_stamp(Source s, std::int64_t t, Apply&& apply, Log&& fill_log) {
    if (!initialized) return reject(s, Reason::not_initialized);
    if (t > x.t_gps_ns + cfg.stamp_tolerance_ns) {
      if (t - x.t_gps_ns > cfg.max_extrapolation_ns || !has_last_imu)
        return reject(s, Reason::ahead_of_state);
      // Propagate to the stamp with the latest IMU sample held (a history epoch of its own).
      ImuSample held = last_imu;
      held.t_gps_ns = t;
      if (!propagate(held).fused) return reject(s, Reason::ahead_of_state);
    }
    std::int64_t target = newest_seq;
    if (t < x.t_gps_ns - cfg.stamp_tolerance_ns) {
      if (x.t_gps_ns - t > cfg.history_horizon_ns) return reject(s, Reason::too_old);
      // Latest epoch not after the stamp (plus tolerance).
      target = -1;
      for (std::int64_t seq = newest_seq; seq >= oldest_seq; --seq) {
        if (epoch(seq).x.t_gps_ns <= t + cfg.stamp_tolerance_ns) {
          target = seq;
          break;
        }
      }
      if (target < 0 || target == newest_seq) {
        if (target < 0) return reject(s, Reason::too_old);
      }
    }
    if (target == newest_seq) {
      UpdateOutcome o = apply();
      if (o.fused) {
        epoch(newest_seq).x = x;  // P was updated in place
        fill_log(push_log(s, t, newest_seq));
      }
      return o;
    }
    // Delayed: fuse at the epoch's own state and covariance (in place: a refused update leaves
    // P untouched), then re-propagate and re-apply what came after.
    Epoch& e = epoch(target);
    const NavState x_now = x;
    const Eigen::Vector3d w_now = w_corrected_b;
    x = e.x;
    P_cur = &e.P;
    w_corrected_b = e.w_corrected_b;
    UpdateOutcome o = apply();
    if (!o.fused) {
      x = x_now;
      P_cur = &epoch(newest_seq).P;
      w_corrected_b = w_now;
      return o;
    }
    e.x = x;
    fill_log(push_log(s, t, target));
    replay_from(target + 1);
    o.delayed = true;
    counter(s).delayed++;
    return o;
  }

  LoggedMeasurement& push_log(Source s, std::int64_t t, std::int64_t epoch_seq) {
    LoggedMeasurement& m = log[static_cast<std::size_t>(log_next % static_cast<std::int64_t>(log.size()))];
    ++log_next;
    m.source = s;
    m.t_gps_ns = t;
    m.epoch_seq = epoch_seq;
    return m;
  }

  void replay_from(std::int64_t first_seq) {
    replaying = true;
    const std::int64_t log_count = std::min<std::int64_t>(log_next, static_cast<std::int64_t>(log.size()));
    for (std::int64_t seq = first_seq; seq <= newest_seq; ++seq) {
      Epoch& e = epoch(seq);
      const std::int64_t dt_ns = e.imu.t_gps_ns - x.t_gps_ns;
      propagate_core(e.imu, dt_ns, e.P);
      e.w_corrected_b = w_corrected_b;
      for (std::int64_t k = log_next - log_count; k < log_next; ++k) {
        const LoggedMeasurement& m = log[static_cast<std::size_t>(k % static_cast<std::int64_t>(log.size()))];
        if (m.epoch_seq == seq) apply_logged(m);
      }
      e.x = x;
    }
    replaying = false;
  }
};

CooperativeFilter::CooperativeFilter(const FilterConfig& config) : impl_(std::make_unique<Impl>(config)) {}
CooperativeFilter::~CooperativeFilter() = default;
CooperativeFilter::CooperativeFilter(CooperativeFilter&&) noexcept = default;
CooperativeFilter& CooperativeFilter::operator=(CooperativeFilter&&) noexcept = default;

bool CooperativeFilter::initialize(const NavState& x0, const InitialSigmas& s) {
  using namespace error_index;
  Impl& m = *impl_;
  const bool sigmas_ok = s.position_ned_m.allFinite() && s.velocity_ned_mps.allFinite() &&
                         s.attitude_rad.allFinite() && s.accel_bias_mps2.allFinite() &&
                         s.gyro_bias_radps.allFinite() && std::isfinite(s.clock_bias_m) &&
                         std::isfinite(s.clock_drift_mps);
  if (!is_finite(x0) || !sigmas_ok || std::abs(x0.lat_rad) >= 0.5 * std::numbers::pi) return false;
  m.x = x0;
  m.x.q_nb.normalize();
  const core::earth::Radii r = core::earth::radii_of_curvature(x0.lat_rad);
  ErrorVector sigma;
  sigma << s.position_ned_m.x() / (r.meridian_m + x0.height_m),
      s.position_ned_m.y() / ((r.transverse_m + x0.height_m) * std::cos(x0.lat_rad)), s.position_ned_m.z(),
      s.velocity_ned_mps, s.attitude_rad, s.accel_bias_mps2, s.gyro_bias_radps, s.clock_bias_m,
      s.clock_drift_mps;
  Epoch& e = m.epoch(0);
  e.P = sigma.array().square().matrix().asDiagonal();
  m.P_cur = &e.P;
  m.initialized = true;
  m.clock_initialized = false;
  m.w_corrected_b.setZero();
  m.newest_seq = 0;
  m.oldest_seq = 0;
  m.log_next = 0;
  e.seq = 0;
  e.x = m.x;
  e.imu = ImuSample{x0.t_gps_ns, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  e.w_corrected_b.setZero();
  return true;
}

bool CooperativeFilter::initialized() const { return impl_->initialized; }

UpdateOutcome CooperativeFilter::propagate(const ImuSample& sample) { return impl_->propagate(sample); }

UpdateOutcome CooperativeFilter::propagate(const ImuIncrement& inc) {
  Impl& m = *impl_;
  if (!m.initialized) return m.reject(Source::imu, Reason::not_initialized);
  if (inc.t_gps_ns <= m.x.t_gps_ns) return m.reject(Source::imu, Reason::time_backwards);
  const double dt = static_cast<double>(inc.t_gps_ns - m.x.t_gps_ns) * kNsToS;
  return m.propagate(ImuSample{inc.t_gps_ns, inc.delta_v_b_mps / dt, inc.delta_theta_b_rad / dt});
}

UpdateOutcome CooperativeFilter::update_pseudoranges(std::int64_t t, std::span<const PseudorangeObs> obs) {
  Impl& m = *impl_;
  if (!m.cfg.use_pseudoranges) return m.reject(Source::pseudorange, Reason::disabled);
  // Keep the finite, plausible observations (rows_excluded counts the others).
  PseudorangeEpochLog& kept = m.pr_scratch;
  kept.count = 0;
  int dropped = 0;
  for (const PseudorangeObs& o : obs) {
    const bool finite =
        o.r_sat_ecef_m.allFinite() && std::isfinite(o.sat_clock_bias_m) && std::isfinite(o.pseudorange_m) &&
        std::isfinite(o.iono_delay_m) && std::isfinite(o.sigma_m) &&
        (!o.has_doppler || (std::isfinite(o.range_rate_mps) && o.v_sat_ecef_mps.allFinite() &&
                            std::isfinite(o.sat_clock_drift_mps) && o.range_rate_sigma_mps > 0.0));
    const double r_sat = o.r_sat_ecef_m.norm();
    const bool plausible = r_sat > 1e7 && r_sat < 1e8 && std::abs(o.pseudorange_m) < 1e9;
    if (!finite || !plausible || kept.count >= kMaxSatellites) {
      ++dropped;
      continue;
    }
    kept.obs[static_cast<std::size_t>(kept.count++)] = o;
  }
  if (kept.count == 0) {
    UpdateOutcome o =
        m.reject(Source::pseudorange, dropped ? Reason::non_finite_input : Reason::too_few_rows);
    o.rows_excluded = dropped;
    return o;
  }
  UpdateOutcome o = m.at_stamp(
      Source::pseudorange, t, [&] { return m.apply_pseudoranges(kept); },
      [&](LoggedMeasurement& l) {
        const int slot = static_cast<int>(m.pr_log_next % static_cast<std::int64_t>(m.pr_log.size()));
        ++m.pr_log_next;
        PseudorangeEpochLog& dst = m.pr_log[static_cast<std::size_t>(slot)];
        dst.count = kept.count;
        std::copy_n(kept.obs.begin(), kept.count, dst.obs.begin());
        l.pseudorange_slot = slot;
      });
  o.rows_excluded += dropped;
  return o;
}

UpdateOutcome CooperativeFilter::update_magnetometer_heading(std::int64_t t, double heading, double sigma) {
  Impl& m = *impl_;
  if (!m.cfg.use_magnetometer) return m.reject(Source::magnetometer, Reason::disabled);
  if (!std::isfinite(heading) || !std::isfinite(sigma))
    return m.reject(Source::magnetometer, Reason::non_finite_input);
  if (!(sigma > 0.0) || std::abs(heading) > 4.0 * std::numbers::pi)
    return m.reject(Source::magnetometer, Reason::absurd_value);
  return m.at_stamp(
      Source::magnetometer, t, [&] { return m.apply_magnetometer(heading, sigma); },
      [&](LoggedMeasurement& l) {
        l.value = heading;
        l.sigma = sigma;
      });
}

UpdateOutcome CooperativeFilter::update_cooperative(const CooperativeObs& obs) {
  Impl& m = *impl_;
  if (!m.cfg.use_cooperative) return m.reject(Source::cooperative, Reason::disabled);
  if (!m.cfg.deputy_allow_list.empty() &&
      std::find(m.cfg.deputy_allow_list.begin(), m.cfg.deputy_allow_list.end(), obs.deputy_id) ==
          m.cfg.deputy_allow_list.end())
    return m.reject(Source::cooperative, Reason::disabled);
  if (!std::isfinite(obs.az_rad) || !std::isfinite(obs.el_rad) || !obs.cov_azel_rad2.allFinite() ||
      !obs.r_sd_ned_m.allFinite() || !obs.cov_r_sd_ned_m2.allFinite())
    return m.reject(Source::cooperative, Reason::non_finite_input);
  if (std::abs(obs.az_rad) > 2.0 * std::numbers::pi || std::abs(obs.el_rad) > 0.5 * std::numbers::pi + 1e-9 ||
      !(obs.cov_azel_rad2.diagonal().array() > 0.0).all() ||
      (obs.cov_r_sd_ned_m2.diagonal().array() < 0.0).any() || obs.r_sd_ned_m.norm() > 1e6)
    return m.reject(Source::cooperative, Reason::absurd_value);
  return m.at_stamp(
      Source::cooperative, obs.t_gps_ns, [&] { return m.apply_cooperative(obs); },
      [&](LoggedMeasurement& l) { l.cooperative = obs; });
}

UpdateOutcome CooperativeFilter::update_position_velocity(const PositionVelocityObs& obs) {
  Impl& m = *impl_;
  const bool finite =
      std::isfinite(obs.lat_rad) && std::isfinite(obs.lon_rad) && std::isfinite(obs.height_m) &&
      obs.cov_position_ned_m2.allFinite() &&
      (!obs.has_velocity || (obs.v_ned_mps.allFinite() && obs.cov_velocity_ned_m2ps2.allFinite()));
  if (!finite) return m.reject(Source::position_velocity, Reason::non_finite_input);
  if (std::abs(obs.lat_rad) > 0.5 * std::numbers::pi || std::abs(obs.height_m) > 1e6 ||
      !(obs.cov_position_ned_m2.diagonal().array() > 0.0).all() ||
      (obs.has_velocity && !(obs.cov_velocity_ned_m2ps2.diagonal().array() > 0.0).all()))
    return m.reject(Source::position_velocity, Reason::absurd_value);
  return m.at_stamp(
      Source::position_velocity, obs.t_gps_ns, [&] { return m.apply_position_velocity(obs); },
      [&](LoggedMeasurement& l) { l.position_velocity = obs; });
}

UpdateOutcome CooperativeFilter::update_zero_velocity(std::int64_t t, double sigma) {
  Impl& m = *impl_;
  if (!std::isfinite(sigma)) return m.reject(Source::zero_velocity, Reason::non_finite_input);
  if (!(sigma > 0.0)) return m.reject(Source::zero_velocity, Reason::absurd_value);
  return m.at_stamp(
      Source::zero_velocity, t, [&] { return m.apply_zero_velocity(sigma); },
      [&](LoggedMeasurement& l) { l.sigma = sigma; });
}

UpdateOutcome CooperativeFilter::update_non_holonomic(std::int64_t t, double sigma_lateral,
                                                      double sigma_vertical) {
  Impl& m = *impl_;
  if (!std::isfinite(sigma_lateral) || !std::isfinite(sigma_vertical))
    return m.reject(Source::non_holonomic, Reason::non_finite_input);
  if (!(sigma_lateral > 0.0) || !(sigma_vertical > 0.0))
    return m.reject(Source::non_holonomic, Reason::absurd_value);
  return m.at_stamp(
      Source::non_holonomic, t, [&] { return m.apply_non_holonomic(sigma_lateral, sigma_vertical); },
      [&](LoggedMeasurement& l) {
        l.value = sigma_lateral;
        l.sigma = sigma_vertical;
      });
}

const NavState& CooperativeFilter::state() const { return impl_->x; }
const ErrorCovariance& CooperativeFilter::covariance() const { return *impl_->P_cur; }
const FilterConfig& CooperativeFilter::config() const { return impl_->cfg; }
void CooperativeFilter::set_use_cooperative(bool on) { impl_->cfg.use_cooperative = on; }
const SourceCounters& CooperativeFilter::counters(Source s) const {
  return impl_->counters[static_cast<int>(s)];
}
const std::vector<DeputyStats>& CooperativeFilter::deputies() const { return impl_->deputies; }
std::span<const std::string> CooperativeFilter::deputies_used_last_epoch() const {
  return impl_->used_last_epoch;
}

}  // namespace coopnav::estimator
