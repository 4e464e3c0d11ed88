#include "coopnav/sim/paper.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace coopnav::sim {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string vec(const Eigen::Vector3d& v, double scale, const char* f = "%.2f") {
  return "[" + fmt(f, v.x() / scale) + ", " + fmt(f, v.y() / scale) + ", " + fmt(f, v.z() / scale) + "]";
}

const FilterErrors* coop(const std::map<std::string, CaseResult>& r, const std::string& name) {
  const auto it = r.find(name);
  return it == r.end() ? nullptr : &it->second.mc.coop.mean;
}
const FilterErrors* nocoop(const std::map<std::string, CaseResult>& r, const std::string& name) {
  const auto it = r.find(name);
  return it == r.end() ? nullptr : &it->second.mc.nocoop.mean;
}

// Fraction of recorded samples (from rms_from_s) whose error lies inside 3 sigma, over all runs.
double inside_3sigma(const CaseResult& c, bool accel, int axis) {
  std::size_t in = 0, n = 0;
  for (const RunResult& run : c.mc.runs) {
    for (const SeriesRow& r : run.coop_series) {
      if (r.t_s < c.scenario.rms_from_s) continue;
      const double e = accel ? r.acc_bias_est[axis] - r.acc_bias_true[axis] : r.att_err_deg[axis];
      const double s = accel ? r.acc_bias_sigma[axis] : r.att_sigma_deg[axis];
      in += std::abs(e) <= 3.0 * s ? 1 : 0;
      ++n;
    }
  }
  return n ? static_cast<double>(in) / static_cast<double>(n) : 0.0;
}

// RMS of the accelerometer (or gyro) bias error of the cooperative (or non-cooperative) filter over
// [t_from, t_to), all runs.
Eigen::Vector3d bias_rms_between(const CaseResult& c, double t_from, double t_to, bool accel,
                                 bool cooperative) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const RunResult& run : c.mc.runs) {
    for (const SeriesRow& r : cooperative ? run.coop_series : run.nocoop_series) {
      if (r.t_s < t_from || r.t_s >= t_to) continue;
      sum += accel ? (r.acc_bias_est - r.acc_bias_true).cwiseAbs2()
                   : (r.gyro_bias_est - r.gyro_bias_true).cwiseAbs2();
      ++n;
    }
  }
  return n ? Eigen::Vector3d((sum / static_cast<double>(n)).cwiseSqrt()) : Eigen::Vector3d::Zero();
}
Eigen::Vector3d accel_rms_between(const CaseResult& c, double t_from, double t_to) {
  return bias_rms_between(c, t_from, t_to, true, true);
}

double horizontal(const Eigen::Vector3d& v) { return std::hypot(v.x(), v.y()); }

// Convergence time of the horizontal accelerometer biases, read the way Figs. 18-19 are: the
// Monte Carlo RMS of the horizontal b_a error at each recorded instant, and the first time after
// which it stays within 1.5 times its RMS over the last 60 s (its converged level). -1 if none.
double convergence_time_s(const CaseResult& c) {
  if (c.mc.runs.empty()) return -1.0;
  const std::size_t rows = c.mc.runs.front().coop_series.size();
  std::vector<double> t(rows), ms(rows, 0.0);
  for (const RunResult& run : c.mc.runs) {
    for (std::size_t i = 0; i < rows && i < run.coop_series.size(); ++i) {
      const SeriesRow& r = run.coop_series[i];
      t[i] = r.t_s;
      const Eigen::Vector3d e = r.acc_bias_est - r.acc_bias_true;
      ms[i] += (e.x() * e.x() + e.y() * e.y()) / static_cast<double>(c.mc.runs.size());
    }
  }
  if (rows == 0) return -1.0;
  const double end = t.back();
  double tail = 0.0;
  std::size_t n_tail = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    if (t[i] >= end - 60.0) {
      tail += ms[i];
      ++n_tail;
    }
  }
  const double level = 1.5 * std::sqrt(tail / static_cast<double>(std::max<std::size_t>(n_tail, 1)));
  double t_conv = -1.0;
  for (std::size_t i = rows; i-- > 0;) {
    if (std::sqrt(ms[i]) > level) break;
    t_conv = t[i];
  }
  return t_conv;
}

}  // namespace

const std::vector<std::string>& paper_case_names() {
  static const std::vector<std::string> names = {
      "mu0_dchi70_r100",        "mu0_dchi70_r40",      "mu0_dchi20_r100",
      "mu0_dchi20_r40",         "mu60_dchi70_r100",    "mu60_dchi70_r40",
      "one_deputy_roll_axis",   "zigzag_chief",        "case1_swapped",
      "case2_rotating_heading", "case3_steady_deputy", "case3_steady_deputy_same_altitude"};
  return names;
}

const std::vector<std::string>& table2_case_names() {
  static const std::vector<std::string> names = {"mu0_dchi20_r100", "mu0_dchi20_r40",   "mu0_dchi70_r100",
                                                 "mu0_dchi70_r40",  "mu60_dchi70_r100", "mu60_dchi70_r40"};
  return names;
}

Verdict judge_table2(const std::map<std::string, CaseResult>& results, double factor) {
  Verdict v;
  v.claim = "Every RMS cell of Table 2 (cooperative filter) within a factor of " + fmt("%.0f", factor) +
            " of the paper";
  int cells = 0, inside = 0;
  std::ostringstream ev;
  for (const std::string& name : table2_case_names()) {
    const auto it = results.find(name);
    if (it == results.end()) continue;
    const PaperReference& ref = it->second.scenario.reference;
    const FilterErrors& e = it->second.mc.coop.mean;
    const std::pair<const std::optional<Eigen::Vector3d>*, const Eigen::Vector3d*> pairs[] = {
        {&ref.acc_bias_rms_mps2, &e.acc_bias_mps2.rms},
        {&ref.gyro_bias_rms_radps, &e.gyro_bias_radps.rms},
        {&ref.att_rms_deg, &e.att_deg.rms}};
    for (const auto& [paper, ours] : pairs) {
      if (!*paper) continue;
      for (int i = 0; i < 3; ++i) {
        const double ratio = (*ours)[i] / (**paper)[i];
        ++cells;
        if (ratio >= 1.0 / factor && ratio <= factor) {
          ++inside;
        } else {
          ev << name << " cell "
             << (paper == pairs[0].first   ? "acc"
                 : paper == pairs[1].first ? "gyro"
                                           : "att")
             << "(" << i + 1 << ") ratio " << fmt("%.2f", ratio) << "; ";
        }
      }
    }
  }
  v.reproduced = cells == 54 && inside == cells;
  v.evidence = std::to_string(inside) + " of " + std::to_string(cells) + " cells within the factor" +
               (ev.str().empty() ? "" : ": outside: " + ev.str());
  return v;
}

std::vector<Verdict> judge_conclusions(const std::map<std::string, CaseResult>& r) {
  std::vector<Verdict> out;

  {  // 1. Two deputies: all biases converge; cooperation beats no cooperation on horizontal accel biases and
     // heading.
    Verdict v;
    v.claim =
        "Two deputies make all biases converge (settled error, last 60 s, a small fraction of the turn-on "
        "sigma); the "
        "cooperative filter beats the non-cooperative one on "
        "horizontal accelerometer biases and heading in every two-deputy case";
    bool ok = true;
    std::ostringstream ev;
    for (const std::string& name : table2_case_names()) {
      const FilterErrors* c = coop(r, name);
      const FilterErrors* n = nocoop(r, name);
      if (!c || !n) {
        ok = false;
        continue;
      }
      // Converged: where the estimate settles, not its mean transient. The Monte Carlo RMS error over
      // the last 60 s of the run (the settled level, as for Figs. 18-19) of every bias well below its
      // turn-on sigma (5 mg, 260 deg/h). Without cooperation the horizontal b_a stay near 0.5 sigma.
      const CaseResult& cr = r.at(name);
      const double end = cr.scenario.duration_s;
      const Eigen::Vector3d acc_tail = bias_rms_between(cr, end - 60.0, end + 1.0, true, true);
      const Eigen::Vector3d gyro_tail = bias_rms_between(cr, end - 60.0, end + 1.0, false, true);
      const Eigen::Vector3d acc_tail_nocoop = bias_rms_between(cr, end - 60.0, end + 1.0, true, false);
      const bool converged = acc_tail.maxCoeff() < 0.3 * 4.9e-2 && gyro_tail.maxCoeff() < 0.1 * 1.26e-3;
      const bool beats = c->acc_bias_mps2.rms.x() < n->acc_bias_mps2.rms.x() &&
                         c->acc_bias_mps2.rms.y() < n->acc_bias_mps2.rms.y() &&
                         c->att_deg.rms.x() < n->att_deg.rms.x();
      ok = ok && converged && beats;
      ev << name << ": acc RMS coop " << vec(c->acc_bias_mps2.rms, 1e-3) << "e-3 vs nocoop "
         << vec(n->acc_bias_mps2.rms, 1e-3) << "e-3, heading " << fmt("%.3f", c->att_deg.rms.x()) << " vs "
         << fmt("%.3f", n->att_deg.rms.x()) << " deg, acc RMS last 60 s coop " << vec(acc_tail, 1e-3)
         << "e-3 vs nocoop " << vec(acc_tail_nocoop, 1e-3) << "e-3 (converged below 14.7e-3), gyro last 60 s "
         << vec(gyro_tail, 1e-5) << "e-5; ";
    }
    v.reproduced = ok;
    v.evidence = ev.str();
    out.push_back(v);
  }
  for (const char* range : {"r100", "r40"}) {  // 2. delta-chi 70 -> 20
    const std::string a = std::string("mu0_dchi70_") + range, b = std::string("mu0_dchi20_") + range;
    Verdict v;
    v.claim = std::string("Reducing delta-chi from 70 to 20 deg (") + range +
              ") lowers pitch error and b_a(1) RMS and raises roll error and b_a(2) RMS";
    const FilterErrors *x = coop(r, a), *y = coop(r, b);
    if (x && y) {
      v.reproduced =
          y->att_deg.rms.y() < x->att_deg.rms.y() && y->acc_bias_mps2.rms.x() < x->acc_bias_mps2.rms.x() &&
          y->att_deg.rms.z() > x->att_deg.rms.z() && y->acc_bias_mps2.rms.y() > x->acc_bias_mps2.rms.y();
      v.evidence = "pitch " + fmt("%.3f", x->att_deg.rms.y()) + " -> " + fmt("%.3f", y->att_deg.rms.y()) +
                   " deg, b_a(1) " + fmt("%.2e", x->acc_bias_mps2.rms.x()) + " -> " +
                   fmt("%.2e", y->acc_bias_mps2.rms.x()) + ", roll " + fmt("%.3f", x->att_deg.rms.z()) +
                   " -> " + fmt("%.3f", y->att_deg.rms.z()) + " deg, b_a(2) " +
                   fmt("%.2e", x->acc_bias_mps2.rms.y()) + " -> " + fmt("%.2e", y->acc_bias_mps2.rms.y()) +
                   " m/s^2";
    }
    out.push_back(v);
  }
  {  // 3. mu 0 -> 60
    Verdict v;
    v.claim =
        "Raising mu from 0 to 60 deg (delta-chi 70, r = 100 m) raises heading error and improves horizontal "
        "accelerometer biases";
    const FilterErrors *x = coop(r, "mu0_dchi70_r100"), *y = coop(r, "mu60_dchi70_r100");
    if (x && y) {
      v.reproduced = y->att_deg.rms.x() > x->att_deg.rms.x() &&
                     horizontal(y->acc_bias_mps2.rms) < horizontal(x->acc_bias_mps2.rms);
      v.evidence = "heading " + fmt("%.3f", x->att_deg.rms.x()) + " -> " + fmt("%.3f", y->att_deg.rms.x()) +
                   " deg, horizontal b_a RMS " + fmt("%.2e", horizontal(x->acc_bias_mps2.rms)) + " -> " +
                   fmt("%.2e", horizontal(y->acc_bias_mps2.rms)) + " m/s^2";
    }
    out.push_back(v);
  }
  {  // 4. r = 40 worse than r = 100
    Verdict v;
    v.claim =
        "r = 40 m is worse than r = 100 m (horizontal accelerometer biases and attitude) for every geometry";
    bool ok = true;
    std::ostringstream ev;
    for (const char* g : {"mu0_dchi20", "mu0_dchi70", "mu60_dchi70"}) {
      const FilterErrors *far = coop(r, std::string(g) + "_r100"), *near = coop(r, std::string(g) + "_r40");
      if (!far || !near) {
        ok = false;
        continue;
      }
      const bool worse = horizontal(near->acc_bias_mps2.rms) > horizontal(far->acc_bias_mps2.rms) &&
                         near->att_deg.rms.norm() > far->att_deg.rms.norm();
      ok = ok && worse;
      ev << g << ": horizontal b_a " << fmt("%.2e", horizontal(far->acc_bias_mps2.rms)) << " (100 m) vs "
         << fmt("%.2e", horizontal(near->acc_bias_mps2.rms)) << " (40 m), |att| "
         << fmt("%.3f", far->att_deg.rms.norm()) << " vs " << fmt("%.3f", near->att_deg.rms.norm())
         << " deg; ";
    }
    v.reproduced = ok;
    v.evidence = ev.str();
    out.push_back(v);
  }
  {  // 5. one deputy on the roll axis
    Verdict v;
    v.claim =
        "With one deputy on the roll axis, roll and b_a(2) stay unobservable but inside their 3-sigma bounds";
    const auto it = r.find("one_deputy_roll_axis");
    const FilterErrors* two = coop(r, "mu0_dchi70_r100");
    if (it != r.end() && two) {
      const FilterErrors& one = it->second.mc.coop.mean;
      const double in_roll = inside_3sigma(it->second, false, 2), in_ba2 = inside_3sigma(it->second, true, 1);
      v.reproduced = one.att_deg.rms.z() > two->att_deg.rms.z() &&
                     one.acc_bias_mps2.rms.y() > two->acc_bias_mps2.rms.y() && in_roll >= 0.95 &&
                     in_ba2 >= 0.95;
      v.evidence = "roll RMS " + fmt("%.3f", one.att_deg.rms.z()) + " deg (two deputies " +
                   fmt("%.3f", two->att_deg.rms.z()) + "), b_a(2) RMS " +
                   fmt("%.2e", one.acc_bias_mps2.rms.y()) + " (two deputies " +
                   fmt("%.2e", two->acc_bias_mps2.rms.y()) + "), inside 3-sigma: roll " +
                   fmt("%.1f", 100 * in_roll) + " %, b_a(2) " + fmt("%.1f", 100 * in_ba2) + " %";
    }
    out.push_back(v);
  }
  {  // 6. zig-zag and relative geometry restore observability; case 1 better than zig-zag
    Verdict v;
    v.claim =
        "Zig-zag chief and relative-geometry variation restore observability (b_a(2), roll better than the "
        "fixed roll-axis deputy); case 1 beats the zig-zag chief";
    const FilterErrors *fixed = coop(r, "one_deputy_roll_axis"), *zz = coop(r, "zigzag_chief"),
                       *c1 = coop(r, "case1_swapped"), *c2 = coop(r, "case2_rotating_heading");
    if (fixed && zz && c1 && c2) {
      v.reproduced = zz->acc_bias_mps2.rms.y() < fixed->acc_bias_mps2.rms.y() &&
                     c1->acc_bias_mps2.rms.y() < fixed->acc_bias_mps2.rms.y() &&
                     c2->acc_bias_mps2.rms.y() < fixed->acc_bias_mps2.rms.y() &&
                     horizontal(c1->acc_bias_mps2.rms) < horizontal(zz->acc_bias_mps2.rms);
      v.evidence =
          "b_a(2) RMS: fixed " + fmt("%.2e", fixed->acc_bias_mps2.rms.y()) + ", zig-zag " +
          fmt("%.2e", zz->acc_bias_mps2.rms.y()) + ", case 1 " + fmt("%.2e", c1->acc_bias_mps2.rms.y()) +
          ", case 2 " + fmt("%.2e", c2->acc_bias_mps2.rms.y()) + "; horizontal b_a case 1 " +
          fmt("%.2e", horizontal(c1->acc_bias_mps2.rms)) + " vs zig-zag " +
          fmt("%.2e", horizontal(zz->acc_bias_mps2.rms)) + "; roll RMS fixed " +
          fmt("%.3f", fixed->att_deg.rms.z()) + ", case 1 " + fmt("%.3f", c1->att_deg.rms.z()) + " deg";
    }
    out.push_back(v);
  }
  {  // 7. steady deputy (Figs. 18-19): slow convergence, judged on the horizontal accelerometer biases
    Verdict v;
    v.claim = "A steady deputy converges only after about 200 s, and one at the chief's altitude does better";
    const auto a = r.find("case3_steady_deputy"), b = r.find("case3_steady_deputy_same_altitude");
    if (a != r.end() && b != r.end()) {
      const double end = a->second.scenario.duration_s;
      const double from = a->second.scenario.rms_from_s;
      const Eigen::Vector3d early = accel_rms_between(a->second, from, 200.0);
      const Eigen::Vector3d late = accel_rms_between(a->second, 200.0, end + 1.0);
      const Eigen::Vector3d whole = accel_rms_between(a->second, from, end + 1.0);
      const Eigen::Vector3d same_alt = accel_rms_between(b->second, from, end + 1.0);
      const Eigen::Vector3d same_alt_late = accel_rms_between(b->second, 200.0, end + 1.0);
      const double t_a = convergence_time_s(a->second), t_b = convergence_time_s(b->second);
      // "Only after about 200 s": converged level reached late (not before 120 s) and the error
      // after 200 s clearly below the one before. "Does better": lower horizontal b_a RMS from
      // 60 s, the number printed in both figures.
      v.reproduced = t_a >= 120.0 && horizontal(late) < 0.7 * horizontal(early) &&
                     horizontal(same_alt) < horizontal(whole);
      v.evidence = "convergence time (horizontal b_a within 1.5x its final level) " + fmt("%.0f", t_a) +
                   " s (same altitude " + fmt("%.0f", t_b) + " s); b_a RMS 60-200 s " + vec(early, 1e-3) +
                   "e-3, after 200 s " + vec(late, 1e-3) +
                   "e-3 (paper [13.0, 7.6, 0.11]e-3); horizontal b_a RMS from 60 s " +
                   fmt("%.2e", horizontal(whole)) + " vs same altitude " + fmt("%.2e", horizontal(same_alt)) +
                   " m/s^2 (same altitude after 200 s " + vec(same_alt_late, 1e-3) + "e-3)";
    }
    out.push_back(v);
  }
  return out;
}

std::string paper_report_markdown(const std::map<std::string, CaseResult>& results,
                                  const std::vector<Verdict>& verdicts, int runs,
                                  const std::string& command) {
  std::ostringstream o;
  o << "# Paper reproduction: Causa & Fasano 2021, Section 5\n\n"
    << "Generated by `" << command << "` (" << runs << " Monte Carlo runs per case, measurement level).\n"
    << "Every assumption the paper leaves open is in the scenario files (`sim/scenarios/paper/`).\n\n"
    << "## Table 2 (cooperative filter, Monte Carlo mean of per-run RMS / max from t = 60 s)\n\n"
    << "| case | range | acc bias RMS [1e-3 m/s^2] ours / paper | gyro bias RMS [1e-5 rad/s] ours / paper | "
       "attitude RMS (psi, theta, phi) [deg] ours / paper |\n|---|---|---|---|---|\n";
  for (const std::string& name : table2_case_names()) {
    const auto it = results.find(name);
    if (it == results.end()) continue;
    const auto& ref = it->second.scenario.reference;
    const auto& e = it->second.mc.coop.mean;
    o << "| " << name << " | " << (name.find("r40") != std::string::npos ? "40" : "100") << " | "
      << vec(e.acc_bias_mps2.rms, 1e-3) << " / "
      << (ref.acc_bias_rms_mps2 ? vec(*ref.acc_bias_rms_mps2, 1e-3) : "-") << " | "
      << vec(e.gyro_bias_radps.rms, 1e-5) << " / "
      << (ref.gyro_bias_rms_radps ? vec(*ref.gyro_bias_rms_radps, 1e-5) : "-") << " | "
      << vec(e.att_deg.rms, 1.0, "%.3f") << " / " << (ref.att_rms_deg ? vec(*ref.att_rms_deg, 1.0) : "-")
      << " |\n";
  }
  o << "\n## Every case, cooperative vs non-cooperative (RMS from t = 60 s)\n\n"
    << "The figures (bias and attitude error with their 3-sigma envelopes, first seed) are drawn from "
       "the CSV series by `scripts/plot DIR/<case>`.\n\n"
    << "| case | paper figures | filter | acc bias RMS [1e-3 m/s^2] | gyro bias RMS [1e-5 rad/s] | attitude "
       "RMS [deg] | "
       "figures |\n|---|---|---|---|---|---|---|\n";
  for (const std::string& name : paper_case_names()) {
    const auto it = results.find(name);
    if (it == results.end()) continue;
    for (int k = 0; k < 2; ++k) {
      const FilterErrors& e = k == 0 ? it->second.mc.coop.mean : it->second.mc.nocoop.mean;
      o << "| " << (k == 0 ? name : "") << " | " << (k == 0 ? it->second.scenario.reference.figures : "")
        << " | " << (k == 0 ? "coop" : "nocoop") << " | " << vec(e.acc_bias_mps2.rms, 1e-3) << " | "
        << vec(e.gyro_bias_radps.rms, 1e-5) << " | " << vec(e.att_deg.rms, 1.0, "%.3f") << " | "
        << (k == 0 ? "[bias error](" + name + "/figures/bias_error.png), [attitude error](" + name +
                         "/figures/attitude_error.png)"
                   : "")
        << " |\n";
    }
  }
  o << "\n## Consistency (ANEES of 6 bias and 3 attitude states over the runs, NIS per row; 95 % chi-square "
       "bands for the number of runs; time fractions from t = 60 s)\n\n"
    << "| case | filter | bias ANEES final [band] | bias in band | attitude ANEES final [band] | attitude in "
       "band | cooperative NIS/row [band] | GNSS NIS/row [band] |\n|---|---|---|---|---|---|---|---|\n";
  for (const std::string& name : paper_case_names()) {
    const auto it = results.find(name);
    if (it == results.end()) continue;
    for (int k = 0; k < 2; ++k) {
      const ConsistencySummary& c =
          k == 0 ? it->second.mc.coop.consistency : it->second.mc.nocoop.consistency;
      auto band = [](const ChiSquareBand& b) {
        return "[" + fmt("%.2f", b.lower) + ", " + fmt("%.2f", b.upper) + "]";
      };
      auto nis = [&](const NisSummary& n) {
        return n.rows == 0 ? std::string("-") : fmt("%.2f", n.per_row) + " " + band(n.band);
      };
      o << "| " << (k == 0 ? name : "") << " | " << (k == 0 ? "coop" : "nocoop") << " | "
        << fmt("%.1f", c.bias.final_anees) << " " << band(c.bias.band) << " | "
        << fmt("%.0f", 100 * c.bias.fraction_inside) << " % | " << fmt("%.1f", c.attitude.final_anees) << " "
        << band(c.attitude.band) << " | " << fmt("%.0f", 100 * c.attitude.fraction_inside) << " % | "
        << nis(c.cooperative) << " | " << nis(c.gnss) << " |\n";
    }
  }
  o << "\n## Conclusions of Section 5\n\n";
  for (const Verdict& v : verdicts) {
    o << "- **" << (v.reproduced ? "reproduced" : "not reproduced") << "**: " << v.claim << ". " << v.evidence
      << "\n";
  }
  return o.str();
}

}  // namespace coopnav::sim
