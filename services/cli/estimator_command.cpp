// coopnav estimator: the chief's cooperative error-state EKF on the bus.
// Subscribes to its own vehicle's imu, mag and gnss/raw, to cdgnss/baseline and vision/los
// (paired per deputy and epoch into the cooperative measurement, eqs. 8-11), and publishes
// coopnav/nav/state at --rate. A second filter without cooperation runs beside it for the
// closing comparison. Satellite orbits come from the scenario's navigation file (the
// gnss/ephemeris stream is not simulated yet). Initial alignment: the first sim/truth of
// the vehicle perturbed by one draw of the initial covariance, as the batch runner does.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "coopnav/sim/initial_estimate.hpp"
#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/estimator/earth.hpp"
#include "coopnav/estimator/geodesy.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "swarm.hpp"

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
  double rate_hz = 2.0;
  double deputy_window_s = 1.0;
  bool compare = true;
  bool trace = false;
};

// What never reached the filter, as two more sources of nav/state: "bus" (samples the bus
// dropped, summed over this process's topics, by reason) and "input" (valid samples the
// service refused: another vehicle's data, IMU samples out of order, unpaired halves).
struct InputCounts {
  std::uint64_t wrong_vehicle = 0, stale_imu = 0, unpaired = 0, unusable_sats = 0;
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

int run_estimator(const Options& opt) {
  swarm::install_stop_handlers();
  const swarm::SimContext ctx = swarm::load_sim(opt.service, false);
  const std::string& me = opt.service.vehicle;
  if (ctx.scenario.chief().id != me) {
    std::fprintf(stderr, "estimator: runs on the chief '%s', not on '%s'\n", ctx.scenario.chief().id.c_str(), me.c_str());
    return 2;
  }
  const sim::Scenario& s = ctx.scenario;
  bus::Bus bus(swarm::bus_options(opt.service, ctx.clock, me));
  bus::Subscription<v1::ImuSample> imu_sub(bus, bus::topic::imu, {}, {}, 16384);
  bus::Subscription<v1::MagSample> mag_sub(bus, bus::topic::mag);
  bus::Subscription<v1::GnssRawEpoch> raw_sub(bus, bus::topic::gnss_raw);
  bus::Subscription<v1::CdgnssBaseline> baseline_sub(bus, bus::topic::cdgnss_baseline);
  bus::Subscription<v1::VisionLos> los_sub(bus, bus::topic::vision_los);
  bus::Subscription<v1::SimTruth> truth_sub(bus, bus::topic::sim_truth);
  bus::Publisher<v1::NavState> nav_pub(bus, bus::topic::nav_state);
  std::printf("estimator: %s on %s domain %d, clock %s\n", me.c_str(), opt.service.dds.c_str(), opt.service.domain,
              ctx.clock.spec().c_str());
  std::fflush(stdout);

  estimator::CooperativeFilter coop(filter_config(s, true)), nocoop(filter_config(s, false));
  const estimator::InitialSigmas sig = sim::initial_sigmas(s);
  bool initialized = false;
  std::int64_t init_ns = 0;
  std::map<std::int64_t, estimator::NavState> truth;  // by stamp, for the closing summary
  std::deque<v1::GnssRawEpoch> raws;
  std::deque<v1::MagSample> mags;
  std::map<std::pair<std::int64_t, std::string>, CoopPartial> partial;
  std::deque<estimator::CooperativeObs> coop_ready;
  std::vector<v1::ImuSample> imu_batch;
  InputCounts in;
  std::uint64_t published = 0;
  const std::int64_t publish_dt_ns = static_cast<std::int64_t>(1e9 / opt.rate_hz);
  std::int64_t next_publish_ns = 0;
  const std::int64_t end_ns = ctx.gps_ns_at(s.duration_s);
  const std::int64_t rms_from_ns = ctx.gps_ns_at(s.rms_from_s);
  ErrorAccumulator acc_coop, acc_nocoop;
  std::int64_t last_imu_ns = 0;
  std::int64_t last_progress_ns = ctx.clock.now_gps_ns();
  v1::NavState out;

  while (!swarm::stop_requested()) {
    const std::int64_t now_ns = ctx.clock.now_gps_ns();
    if (now_ns > end_ns + 3'000'000'000) break;
    while (auto t = truth_sub.take()) {
      if (t->vehicle != me) continue;
      truth[t->message.header().t_gps_ns()] = truth_state(t->message);
      while (truth.size() > 20000) truth.erase(truth.begin());
    }
    if (!initialized) {
      if (truth.empty()) {
        while (imu_sub.take()) ++in.stale_imu;
        swarm::nap_ms(5);
        continue;
      }
      const estimator::NavState x0 = sim::perturbed_initial_estimate(truth.rbegin()->second, sig, ctx.seed);
      coop.initialize(x0, sig);
      nocoop.initialize(x0, sig);
      init_ns = x0.t_gps_ns;
      last_imu_ns = init_ns;
      next_publish_ns = (init_ns / publish_dt_ns + 1) * publish_dt_ns;
      initialized = true;
      std::printf("estimator: aligned at t=%.2f s from sim/truth\n", static_cast<double>(init_ns - ctx.t0_gps_ns) * 1e-9);
      std::fflush(stdout);
    }
    while (auto r = raw_sub.take()) {
      if (r->vehicle != me) ++in.wrong_vehicle;
      else raws.push_back(std::move(r->message));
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
    for (const auto& m : imu_batch) {
      const std::int64_t t_ns = m.header().t_gps_ns();
      if (t_ns <= last_imu_ns) {
        ++in.stale_imu;
        continue;
      }
      estimator::ImuSample sample;
      sample.t_gps_ns = t_ns;
      sample.specific_force_b_mps2 = vec(m.rates().specific_force_b_mps2());
      sample.angular_rate_b_radps = vec(m.rates().angular_rate_b_radps());
      coop.propagate(sample);
      if (opt.compare) nocoop.propagate(sample);
      last_imu_ns = t_ns;

      while (!raws.empty() && raws.front().header().t_gps_ns() <= t_ns) {
        const auto& st = coop.state();
        const Eigen::Vector3d r_rx = estimator::geodesy::geodetic_to_ecef(st.lat_rad, st.lon_rad, st.height_m);
        const auto prs = pseudoranges(raws.front(), *ctx.nav, r_rx, in.unusable_sats);
        const std::int64_t te = raws.front().header().t_gps_ns();
        if (te > init_ns) {
          coop.update_pseudoranges(te, prs);
          if (opt.compare) nocoop.update_pseudoranges(te, prs);
        }
        raws.pop_front();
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
        out.set_mode(v1::NAV_MODE_NAVIGATING);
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
        for (const char* label : {"dlat", "dlon", "dh", "dvn", "dve", "dvd", "rho_n", "rho_e", "rho_d", "dba_x", "dba_y", "dba_z",
                                  "dbg_x", "dbg_y", "dbg_z", "clock_bias", "clock_drift"})
          out.add_error_state_labels(label);
        std::uint64_t rejected = 0;
        fill_sources(out, coop, rejected);
        fill_input_sources(out, bus, in);
        for (const auto& d : coop.deputies()) {
          if (d.last_fused_t_gps_ns > 0 &&
              static_cast<double>(t_ns - d.last_fused_t_gps_ns) * 1e-9 <= opt.deputy_window_s + 1.0 / s.cooperative.rate_hz)
            out.add_deputies_used(d.deputy_id);
        }
        out.set_cooperation_enabled(true);
        out.set_imu_samples(coop.counters(estimator::Source::imu).fused);
        out.set_rejected_measurements(rejected);
        if (nav_pub.publish(out) == bus::PublishResult::ok) ++published;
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
                  static_cast<double>(last_imu_ns - ctx.t0_gps_ns) * 1e-9, static_cast<unsigned long long>(published),
                  coop.deputies().size());
      std::fflush(stdout);
    }
    if (opt.trace) std::fflush(stdout);
    swarm::nap_ms(opt.trace ? 1 : 3);
  }
  std::printf("estimator: done: %llu nav/state published; rejected before fusing: %llu wrong vehicle, %llu stale IMU, "
              "%llu unpaired cooperative halves, %llu unusable satellites\n",
              static_cast<unsigned long long>(published), static_cast<unsigned long long>(in.wrong_vehicle),
              static_cast<unsigned long long>(in.stale_imu), static_cast<unsigned long long>(in.unpaired),
              static_cast<unsigned long long>(in.unusable_sats));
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
  cmd->add_option("--rate", opt->rate_hz, "nav/state rate, Hz of simulated time")->check(CLI::Range(0.1, 200.0));
  cmd->add_option("--deputy-window", opt->deputy_window_s, "a deputy counts as used when fused within this many seconds")
      ->check(CLI::Range(0.1, 60.0));
  cmd->add_flag("--trace", opt->trace, "print 'trace fused ID EPOCH_MS WALL_NS' per fused cooperative epoch (latency benchmark)");
  cmd->add_flag("!--no-compare", opt->compare, "do not run the non-cooperative filter beside it");
  cmd->callback([&registry, opt] {
    registry.action = [opt] {
      try {
        return run_estimator(*opt);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "estimator: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
