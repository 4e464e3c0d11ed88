#include "coopnav/services/evaluate/evaluator.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>

#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/estimator/error_state.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"

namespace coopnav::evaluation {
namespace {

namespace ei = estimator::error_index;
using core::kDeg_rad;
constexpr std::int64_t kMatch_ns = 60'000'000;  // a nav/state is scored on the truth within this
constexpr std::size_t kMaxPending = 20'000;     // estimates waiting for their truth (sim/truth stopped)

Eigen::Vector3d vec(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

estimator::NavState from_truth(const v1::SimTruth& t) {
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

estimator::NavState from_nav(const v1::NavState& m) {
  estimator::NavState x;
  x.t_gps_ns = m.header().t_gps_ns();
  x.lat_rad = m.position().lat_rad();
  x.lon_rad = m.position().lon_rad();
  x.height_m = m.position().height_m();
  x.v_ned_mps = vec(m.v_ned_mps());
  x.q_nb = Eigen::Quaterniond(m.q_nb().w(), m.q_nb().x(), m.q_nb().y(), m.q_nb().z()).normalized();
  x.accel_bias_b_mps2 = vec(m.accel_bias_b_mps2());
  x.gyro_bias_b_radps = vec(m.gyro_bias_b_radps());
  return x;
}

// Heading, pitch and roll differences, deg, wrapped.
Eigen::Vector3d attitude_error_deg(const estimator::NavState& est, const estimator::NavState& truth) {
  const Eigen::Vector3d e = estimator::euler_321_rad(est.q_nb), t = estimator::euler_321_rad(truth.q_nb);
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) d[i] = core::wrap_pi(e[i] - t[i]) / kDeg_rad;
  return d;
}

struct Accumulator {
  Eigen::Vector3d sq_acc = Eigen::Vector3d::Zero(), sq_gyro = Eigen::Vector3d::Zero(),
                  sq_att = Eigen::Vector3d::Zero();
  int n = 0;
  void add(const estimator::NavState& est, const estimator::NavState& truth) {
    sq_acc += (est.accel_bias_b_mps2 - truth.accel_bias_b_mps2).cwiseAbs2();
    sq_gyro += (est.gyro_bias_b_radps - truth.gyro_bias_b_radps).cwiseAbs2();
    sq_att += attitude_error_deg(est, truth).cwiseAbs2();
    ++n;
  }
  ErrorSummary summary() const {
    ErrorSummary s;
    s.samples = n;
    if (n == 0) return s;
    s.acc_bias_rms_mps2 = (sq_acc / n).cwiseSqrt();
    s.gyro_bias_rms_radps = (sq_gyro / n).cwiseSqrt();
    s.att_rms_deg = (sq_att / n).cwiseSqrt();
    return s;
  }
};

std::string summary_line(const char* label, const ErrorSummary& s) {
  char buf[512];
  if (s.samples == 0) {
    std::snprintf(buf, sizeof buf, "summary %-6s no samples after the RMS start", label);
    return buf;
  }
  const Eigen::Vector3d &a = s.acc_bias_rms_mps2, &g = s.gyro_bias_rms_radps, &t = s.att_rms_deg;
  std::snprintf(
      buf, sizeof buf,
      "summary %-6s acc bias RMS [%.2e %.2e %.2e] m/s^2  gyro bias RMS [%.2e %.2e %.2e] rad/s  att RMS "
      "[%.3f %.3f %.3f] deg  (%d samples)",
      label, a.x(), a.y(), a.z(), g.x(), g.y(), g.z(), t.x(), t.y(), t.z(), s.samples);
  return buf;
}

}  // namespace

struct Evaluator::Impl {
  EvaluatorConfig config;
  bus::Subscription<v1::SimTruth> truth_sub;
  bus::Subscription<v1::NavState> nav_sub;
  std::unique_ptr<estimator_service::EstimatorCore> nocoop_core;
  std::unique_ptr<estimator_service::EstimatorNode> nocoop_node;
  std::map<std::int64_t, estimator::NavState> truth;                              // by stamp
  std::deque<std::pair<estimator::NavState, bool>> coop_pending, nocoop_pending;  // (estimate, navigating)
  Accumulator coop, nocoop;
  bool chief_navigating = false;
  std::uint64_t unscored = 0;
  std::vector<std::string> events;

  Impl(bus::Bus& bus, EvaluatorConfig c)
      : config(std::move(c)), truth_sub(bus, bus::topic::sim_truth), nav_sub(bus, bus::topic::nav_state) {
    if (config.nocoop) {
      config.nocoop->filter.use_cooperative = false;
      nocoop_core = std::make_unique<estimator_service::EstimatorCore>(*config.nocoop);
      estimator_service::NodeOptions o;
      o.publish = false;
      nocoop_node = std::make_unique<estimator_service::EstimatorNode>(bus, *nocoop_core, o);
    }
  }

  const estimator::NavState* truth_near(std::int64_t t_ns) const {
    const auto it = truth.lower_bound(t_ns - kMatch_ns);
    if (it == truth.end() || std::llabs(it->first - t_ns) > kMatch_ns) return nullptr;
    return &it->second;
  }

  // Scores what has its truth; drops what never will (the truth has moved past it, or `final`).
  void score(std::deque<std::pair<estimator::NavState, bool>>& pending, Accumulator& acc,
             bool report_alignment, bool final = false) {
    const std::int64_t latest = truth.empty() ? 0 : truth.rbegin()->first;
    while (pending.size() > kMaxPending) {
      pending.pop_front();
      ++unscored;
    }
    while (!pending.empty()) {
      const auto& [x, navigating] = pending.front();
      const estimator::NavState* t = truth_near(x.t_gps_ns);
      if (t == nullptr && !final && latest <= x.t_gps_ns + kMatch_ns) break;  // its truth may still come
      if (t == nullptr) ++unscored;
      if (t != nullptr) {
        if (navigating && x.t_gps_ns >= config.rms_from_gps_ns) acc.add(x, *t);
        if (report_alignment && navigating && !chief_navigating) report(x, *t);
      }
      if (report_alignment) chief_navigating = navigating;
      pending.pop_front();
    }
  }

  void report(const estimator::NavState& x, const estimator::NavState& t) {
    const Eigen::Vector3d d = attitude_error_deg(x, t);
    const auto r = core::earth::radii_of_curvature(t.lat_rad);
    const Eigen::Vector3d dp((x.lat_rad - t.lat_rad) * (r.meridian_m + t.height_m),
                             (x.lon_rad - t.lon_rad) * (r.transverse_m + t.height_m) * std::cos(t.lat_rad),
                             t.height_m - x.height_m);
    char buf[512];
    std::snprintf(
        buf, sizeof buf,
        "alignment error against sim/truth (not used to align), at the first navigating nav/state: heading "
        "%.4f deg, pitch %.4f deg, roll %.4f deg, position %.2f m, velocity %.3f m/s",
        d.x(), d.y(), d.z(), dp.norm(), (t.v_ned_mps - x.v_ned_mps).norm());
    events.emplace_back(buf);
  }
};

Evaluator::Evaluator(bus::Bus& bus, EvaluatorConfig config)
    : impl_(std::make_unique<Impl>(bus, std::move(config))) {}
Evaluator::~Evaluator() = default;

void Evaluator::poll(std::int64_t now_gps_ns) {
  Impl& s = *impl_;
  while (auto t = s.truth_sub.take()) {
    if (t->vehicle != s.config.chief) continue;
    s.truth[t->message.header().t_gps_ns()] = from_truth(t->message);
    while (s.truth.size() > 20000) s.truth.erase(s.truth.begin());
  }
  while (auto n = s.nav_sub.take()) {
    if (n->vehicle != s.config.chief) continue;
    s.coop_pending.emplace_back(from_nav(n->message), n->message.mode() == v1::NAV_MODE_NAVIGATING);
  }
  if (s.nocoop_node) {
    for (const v1::NavState& m : s.nocoop_node->poll(now_gps_ns))
      s.nocoop_pending.emplace_back(from_nav(m), m.mode() == v1::NAV_MODE_NAVIGATING);
    (void)s.nocoop_core->take_events();
  }
  s.score(s.coop_pending, s.coop, true);
  s.score(s.nocoop_pending, s.nocoop, false);
}

void Evaluator::finish(std::int64_t now_gps_ns) {
  poll(now_gps_ns);
  impl_->score(impl_->coop_pending, impl_->coop, true, true);
  impl_->score(impl_->nocoop_pending, impl_->nocoop, false, true);
}

std::uint64_t Evaluator::unscored() const { return impl_->unscored; }

std::vector<std::string> Evaluator::take_events() { return std::exchange(impl_->events, {}); }
ErrorSummary Evaluator::coop() const { return impl_->coop.summary(); }
std::optional<ErrorSummary> Evaluator::nocoop() const {
  if (!impl_->nocoop_node) return std::nullopt;
  return impl_->nocoop.summary();
}

std::vector<std::string> Evaluator::summary_lines() const {
  std::vector<std::string> lines{summary_line("coop", coop())};
  if (const auto n = nocoop()) lines.push_back(summary_line("nocoop", *n));
  return lines;
}

}  // namespace coopnav::evaluation
