#include "coopnav/sim/consistency.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "coopnav/estimator/chi_square.hpp"

namespace coopnav::sim {
namespace {

// Wilson-Hilferty: (X / k)^(1/3) is close to normal with mean 1 - 2 / (9k), variance 2 / (9k).
double wilson_hilferty(double z, double k) {
  const double v = 2.0 / (9.0 * k);
  const double c = 1.0 - v + z * std::sqrt(v);
  return k * c * c * c;
}

double quantile(double probability, double z, std::int64_t dof) {
  // The incomplete-gamma series of chi_square_cdf needs about sqrt(74 dof) terms: exact up to 1000.
  if (dof <= 1000) return estimator::chi_square_quantile(probability, static_cast<int>(dof));
  return wilson_hilferty(z, static_cast<double>(dof));
}

}  // namespace

ChiSquareBand chi_square_band_95(std::int64_t total_dof, double divisor) {
  if (total_dof < 1 || !(divisor > 0.0)) return {};
  constexpr double kZ975 = 1.959963984540054;
  return {quantile(0.025, -kZ975, total_dof) / divisor, quantile(0.975, kZ975, total_dof) / divisor};
}

double nees(const Eigen::VectorXd& e, const Eigen::MatrixXd& P) {
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success || e.size() != P.rows()) return std::numeric_limits<double>::quiet_NaN();
  return e.dot(llt.solve(e));
}

namespace {

AneesSummary anees_of(const std::vector<const std::vector<ConsistencySample>*>& runs, std::size_t samples,
                      int states, double from_s, double ConsistencySample::*field) {
  AneesSummary a;
  a.states = states;
  a.runs = static_cast<int>(runs.size());
  a.band =
      chi_square_band_95(static_cast<std::int64_t>(runs.size()) * states, static_cast<double>(runs.size()));
  int counted = 0, inside = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < samples; ++i) {
    double total = 0.0;
    int n = 0;
    double t = 0.0;
    for (const auto* r : runs) {
      if (i >= r->size()) continue;
      total += (*r)[i].*field;
      t = (*r)[i].t_s;
      ++n;
    }
    if (n == 0) continue;
    // A band per sample: a run that ended early leaves fewer runs there.
    const double anees = total / n;
    a.t_s.push_back(t);
    a.anees.push_back(anees);
    a.final_anees = anees;
    if (t + 1e-9 < from_s) continue;
    ++counted;
    sum += anees;
    const ChiSquareBand band =
        n == a.runs ? a.band : chi_square_band_95(static_cast<std::int64_t>(n) * states, n);
    inside += band.contains(anees) ? 1 : 0;
  }
  if (counted > 0) {
    a.mean_anees = sum / counted;
    a.fraction_inside = static_cast<double>(inside) / counted;
  }
  return a;
}

NisSummary nis_of(const std::vector<const std::vector<ConsistencySample>*>& runs, std::size_t samples,
                  double from_s, double ConsistencySample::*nis, int ConsistencySample::*rows) {
  NisSummary s;
  double total = 0.0;
  int inside = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    double sum = 0.0;
    std::int64_t m = 0;
    bool late = false;
    for (const auto* r : runs) {
      if (i >= r->size()) continue;
      late = (*r)[i].t_s + 1e-9 >= from_s;
      sum += (*r)[i].*nis;
      m += (*r)[i].*rows;
    }
    if (!late || m == 0) continue;
    ++s.epochs;
    total += sum;
    s.rows += static_cast<std::uint64_t>(m);
    inside += chi_square_band_95(m, static_cast<double>(m)).contains(sum / static_cast<double>(m)) ? 1 : 0;
  }
  if (s.rows > 0) {
    s.per_row = total / static_cast<double>(s.rows);
    s.band = chi_square_band_95(static_cast<std::int64_t>(s.rows), static_cast<double>(s.rows));
    s.fraction_inside = static_cast<double>(inside) / s.epochs;
  }
  return s;
}

}  // namespace

ConsistencySummary summarize_consistency(const std::vector<const std::vector<ConsistencySample>*>& runs,
                                         double from_s) {
  ConsistencySummary c;
  c.from_s = from_s;
  std::size_t samples = 0;
  for (const auto* r : runs) samples = std::max(samples, r->size());
  if (runs.empty()) return c;
  c.bias = anees_of(runs, samples, 6, from_s, &ConsistencySample::nees_bias);
  c.attitude = anees_of(runs, samples, 3, from_s, &ConsistencySample::nees_attitude);
  c.cooperative = nis_of(runs, samples, from_s, &ConsistencySample::nis_cooperative,
                         &ConsistencySample::rows_cooperative);
  c.gnss = nis_of(runs, samples, from_s, &ConsistencySample::nis_gnss, &ConsistencySample::rows_gnss);
  return c;
}

std::string describe(const ConsistencySummary& c) {
  char buf[512];
  auto nis = [](const NisSummary& n) {
    char b[160];
    if (n.rows == 0) return std::string("-");
    std::snprintf(b, sizeof b, "%.2f [%.3f, %.3f], %.0f %% of epochs inside", n.per_row, n.band.lower,
                  n.band.upper, 100.0 * n.fraction_inside);
    return std::string(b);
  };
  std::snprintf(
      buf, sizeof buf,
      "bias ANEES final %.1f, mean %.1f [%.2f, %.2f] (%d states, %d runs), %.0f %% of the time inside "
      "from %.0f s; attitude ANEES final %.1f, mean %.1f [%.2f, %.2f], %.0f %% inside; NIS/row "
      "cooperative %s; gnss %s",
      c.bias.final_anees, c.bias.mean_anees, c.bias.band.lower, c.bias.band.upper, c.bias.states, c.bias.runs,
      100.0 * c.bias.fraction_inside, c.from_s, c.attitude.final_anees, c.attitude.mean_anees,
      c.attitude.band.lower, c.attitude.band.upper, 100.0 * c.attitude.fraction_inside,
      nis(c.cooperative).c_str(), nis(c.gnss).c_str());
  return buf;
}

}  // namespace coopnav::sim
