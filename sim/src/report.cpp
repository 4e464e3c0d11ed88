#include "coopnav/sim/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "plot.hpp"

namespace coopnav::sim {
namespace {

std::string triple(const Eigen::Vector3d& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g, %.6g]", v.x(), v.y(), v.z());
  return buf;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string band_json(const ChiSquareBand& b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g]", b.lower, b.upper);
  return buf;
}

// ANEES and NIS against their 95 % chi-square bands (consistency.hpp).
std::string consistency_json(const ConsistencySummary& c, const std::string& indent) {
  std::ostringstream o;
  auto anees = [&](const char* name, const AneesSummary& a) {
    o << indent << "  \"" << name << "\": {\"states\": " << a.states << ", \"runs\": " << a.runs
      << ", \"band\": " << band_json(a.band) << ", \"final\": " << a.final_anees
      << ", \"final_inside\": " << (a.band.contains(a.final_anees) ? "true" : "false")
      << ", \"mean\": " << a.mean_anees << ", \"fraction_inside\": " << a.fraction_inside << "},\n";
  };
  auto nis = [&](const char* name, const NisSummary& n, bool last) {
    o << indent << "  \"" << name << "\": {\"rows\": " << n.rows << ", \"per_row\": " << n.per_row
      << ", \"band\": " << band_json(n.band)
      << ", \"inside\": " << (n.band.contains(n.per_row) ? "true" : "false") << ", \"epochs\": " << n.epochs
      << ", \"fraction_inside\": " << n.fraction_inside << "}" << (last ? "\n" : ",\n");
  };
  o << "{\n" << indent << "  \"from_s\": " << c.from_s << ",\n";
  anees("bias_anees", c.bias);
  anees("attitude_anees", c.attitude);
  nis("cooperative_nis", c.cooperative, false);
  nis("gnss_nis", c.gnss, true);
  o << indent << "}";
  return o.str();
}

// DIR/consistency.csv: ANEES of both filters over time with the band for the number of runs.
void write_consistency_csv(const MonteCarloResult& mc, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  const ConsistencySummary& c = mc.coop.consistency;
  const ConsistencySummary& n = mc.nocoop.consistency;
  out << "t_s,coop_bias_anees,nocoop_bias_anees,bias_band_lower,bias_band_upper,coop_attitude_anees,"
         "nocoop_attitude_anees,attitude_band_lower,attitude_band_upper\n";
  char buf[256];
  for (std::size_t i = 0; i < c.bias.t_s.size() && i < n.bias.t_s.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.3f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", c.bias.t_s[i],
                  c.bias.anees[i], n.bias.anees[i], c.bias.band.lower, c.bias.band.upper, c.attitude.anees[i],
                  n.attitude.anees[i], c.attitude.band.lower, c.attitude.band.upper);
    out << buf;
  }
}

std::string filter_block(const Aggregate& a, const std::string& indent) {
  std::ostringstream o;
  const FilterErrors& m = a.mean;
  const FilterErrors& s = a.spread;
  o << "{\n"
    << indent << "  \"rms\": {\"acc_bias_mps2\": " << triple(m.acc_bias_mps2.rms)
    << ", \"gyro_bias_radps\": " << triple(m.gyro_bias_radps.rms)
    << ", \"att_deg\": " << triple(m.att_deg.rms) << "},\n"
    << indent << "  \"max\": {\"acc_bias_mps2\": " << triple(m.acc_bias_mps2.max)
    << ", \"gyro_bias_radps\": " << triple(m.gyro_bias_radps.max)
    << ", \"att_deg\": " << triple(m.att_deg.max) << "},\n"
    << indent << "  \"rms_spread\": {\"acc_bias_mps2\": " << triple(s.acc_bias_mps2.rms)
    << ", \"gyro_bias_radps\": " << triple(s.gyro_bias_radps.rms)
    << ", \"att_deg\": " << triple(s.att_deg.rms) << "},\n"
    << indent << "  \"max_spread\": {\"acc_bias_mps2\": " << triple(s.acc_bias_mps2.max)
    << ", \"gyro_bias_radps\": " << triple(s.gyro_bias_radps.max)
    << ", \"att_deg\": " << triple(s.att_deg.max) << "},\n"
    << indent << "  \"mean_final_nees_biases\": " << m.final_nees << ",\n"
    << indent << "  \"consistency\": " << consistency_json(a.consistency, indent + "  ") << ",\n"
    << indent << "  \"fused_total\": {\"cooperative\": " << m.cooperative_fused
    << ", \"pseudorange\": " << m.pseudorange_fused << ", \"magnetometer\": " << m.magnetometer_fused
    << "},\n"
    << indent << "  \"rejected_total\": {\"cooperative\": " << m.cooperative_rejected
    << ", \"pseudorange\": " << m.pseudorange_rejected << ", \"magnetometer\": " << m.magnetometer_rejected
    << "},\n"
    << indent << "  \"cdgnss_baselines\": {\"fixed\": " << m.cdgnss_fixed << ", \"float\": " << m.cdgnss_float
    << ", \"dropped\": " << m.cdgnss_dropped << "},\n"
    << indent << "  \"camera\": {\"frames\": " << m.camera_frames << ", \"measured\": " << m.camera_measured
    << ", \"missed\": " << m.camera_missed << ", \"pixel_rms_px\": " << m.camera_pixel_rms_px
    << ", \"pixel_nees\": " << m.camera_pixel_nees << ", \"los_rms_deg\": " << m.camera_los_rms_deg << "},\n"
    << indent << "  \"rejected_by_reason\": {";
  bool first = true;
  for (const auto& [key, count] : m.rejected_by_reason) {
    o << (first ? "" : ", ") << "\"" << json_escape(key) << "\": " << count;
    first = false;
  }
  o << "}\n" << indent << "}";
  return o.str();
}

void write_csv(const std::vector<SeriesRow>& rows, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  out << "t_s";
  for (const char* q : {"acc_bias_est", "acc_bias_true", "acc_bias_sigma"})
    out << ',' << q << "1_mps2," << q << "2_mps2," << q << "3_mps2";
  for (const char* q : {"gyro_bias_est", "gyro_bias_true", "gyro_bias_sigma"})
    out << ',' << q << "1_radps," << q << "2_radps," << q << "3_radps";
  out << ",heading_err_deg,pitch_err_deg,roll_err_deg,heading_sigma_deg,pitch_sigma_deg,roll_sigma_deg\n";
  char buf[64];
  auto put3 = [&](const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9g", v[i]);
      out << buf;
    }
  };
  for (const SeriesRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%.3f", r.t_s);
    out << buf;
    put3(r.acc_bias_est);
    put3(r.acc_bias_true);
    put3(r.acc_bias_sigma);
    put3(r.gyro_bias_est);
    put3(r.gyro_bias_true);
    put3(r.gyro_bias_sigma);
    put3(r.att_err_deg);
    put3(r.att_sigma_deg);
    out << '\n';
  }
}

const cv::Scalar kRed(40, 40, 220), kBlack(0, 0, 0), kBlue(200, 90, 20), kGrey(170, 170, 170);

void write_figures(const Scenario& s, const RunResult& run, const std::string& dir) {
  auto column = [](const std::vector<SeriesRow>& rows, auto get) {
    std::vector<double> v;
    v.reserve(rows.size());
    for (const auto& r : rows) v.push_back(get(r));
    return v;
  };
  const auto t = column(run.coop_series, [](const SeriesRow& r) { return r.t_s; });
  std::vector<plot::Panel> bias_panels;
  const char* axis[3] = {"(1)", "(2)", "(3)"};
  for (int kind = 0; kind < 2; ++kind) {
    for (int i = 0; i < 3; ++i) {
      plot::Panel p;
      p.title = std::string(kind == 0 ? "accelerometer bias b_a" : "gyro bias b_g") + axis[i];
      p.y_label = kind == 0 ? "m/s^2" : "rad/s";
      auto est = [&](const std::vector<SeriesRow>& rows) {
        return column(rows,
                      [&](const SeriesRow& r) { return kind == 0 ? r.acc_bias_est[i] : r.gyro_bias_est[i]; });
      };
      const auto truth = column(run.coop_series, [&](const SeriesRow& r) {
        return kind == 0 ? r.acc_bias_true[i] : r.gyro_bias_true[i];
      });
      auto bound = [&](double sign) {
        return column(run.coop_series, [&](const SeriesRow& r) {
          return kind == 0 ? r.acc_bias_true[i] + sign * 3 * r.acc_bias_sigma[i]
                           : r.gyro_bias_true[i] + sign * 3 * r.gyro_bias_sigma[i];
        });
      };
      p.lines.push_back({t, bound(+1), kGrey, 1, "coop 3-sigma"});
      p.lines.push_back({t, bound(-1), kGrey, 1, ""});
      p.lines.push_back({t, est(run.nocoop_series), kBlue, 1, "no cooperation"});
      p.lines.push_back({t, est(run.coop_series), kBlack, 2, "cooperative"});
      p.lines.push_back({t, truth, kRed, 1, "reference"});
      bias_panels.push_back(std::move(p));
    }
  }
  const std::string heading = s.name + " (seed " + std::to_string(run.seed) + "): " + s.description;
  // Reorder so accelerometers fill the left column and gyros the right one.
  std::vector<plot::Panel> ordered;
  for (int i = 0; i < 3; ++i) {
    ordered.push_back(bias_panels[static_cast<std::size_t>(i)]);
    ordered.push_back(bias_panels[static_cast<std::size_t>(3 + i)]);
  }
  cv::imwrite(dir + "/biases.png", plot::draw(ordered, 2, "t [s]", heading));

  std::vector<plot::Panel> att_panels;
  const char* names[3] = {"heading error", "pitch error", "roll error"};
  for (int i = 0; i < 3; ++i) {
    plot::Panel p;
    p.title = names[i];
    p.y_label = "deg";
    auto sig = [&](double sign) {
      return column(run.coop_series, [&](const SeriesRow& r) { return sign * 3 * r.att_sigma_deg[i]; });
    };
    p.lines.push_back({t, sig(+1), kGrey, 1, "coop 3-sigma"});
    p.lines.push_back({t, sig(-1), kGrey, 1, ""});
    p.lines.push_back({t, column(run.nocoop_series, [&](const SeriesRow& r) { return r.att_err_deg[i]; }),
                       kBlue, 1, "no cooperation"});
    p.lines.push_back({t, column(run.coop_series, [&](const SeriesRow& r) { return r.att_err_deg[i]; }),
                       kBlack, 2, "cooperative"});
    att_panels.push_back(std::move(p));
  }
  cv::imwrite(dir + "/attitude.png", plot::draw(att_panels, 1, "t [s]", heading));
}

// figures/consistency.png: log10 of both filters' ANEES over time with the 95 % band (grey).
void write_consistency_figure(const Scenario& s, const MonteCarloResult& mc, const std::string& path) {
  const ConsistencySummary& c = mc.coop.consistency;
  const ConsistencySummary& n = mc.nocoop.consistency;
  if (c.bias.t_s.empty() || n.bias.t_s.size() != c.bias.t_s.size()) return;
  std::vector<plot::Panel> panels;
  for (const auto& [title, coop, nocoop] :
       {std::tuple{"bias ANEES (6 states)", &c.bias, &n.bias},
        std::tuple{"attitude ANEES (3 states)", &c.attitude, &n.attitude}}) {
    auto log10_of = [](const std::vector<double>& v) {
      std::vector<double> out;
      out.reserve(v.size());
      for (const double x : v) out.push_back(std::log10(std::max(x, 1e-3)));
      return out;
    };
    const std::vector<double> lower(coop->t_s.size(), std::log10(coop->band.lower)),
        upper(coop->t_s.size(), std::log10(coop->band.upper));
    plot::Panel p;
    p.title = std::string(title) + ", " + std::to_string(coop->runs) + " runs";
    p.y_label = "log10";
    p.lines.push_back({coop->t_s, upper, kGrey, 1, "95 % band"});
    p.lines.push_back({coop->t_s, lower, kGrey, 1, ""});
    p.lines.push_back({coop->t_s, log10_of(nocoop->anees), kBlue, 1, "no cooperation"});
    p.lines.push_back({coop->t_s, log10_of(coop->anees), kBlack, 2, "cooperative"});
    panels.push_back(std::move(p));
  }
  cv::imwrite(path, plot::draw(panels, 1, "t [s]", s.name + ": ANEES over the runs, log10"));
}

}  // namespace

std::string summary_json(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt) {
  std::ostringstream o;
  o << "{\n"
    << "  \"scenario\": \"" << json_escape(s.name) << "\",\n"
    << "  \"description\": \"" << json_escape(s.description) << "\",\n"
    << "  \"runs\": " << mc.runs.size() << ",\n"
    << "  \"fidelity\": \"" << to_string(opt.fidelity) << "\",\n"
    << "  \"duration_s\": " << (opt.duration_s > 0 ? std::min(opt.duration_s, s.duration_s) : s.duration_s)
    << ",\n"
    << "  \"rms_from_s\": " << s.rms_from_s << ",\n"
    << "  \"first_seed\": " << s.seed << ",\n"
    << "  \"wall_time_s\": " << mc.wall_time_s << ",\n"
    << "  \"coop\": " << filter_block(mc.coop, "  ") << ",\n"
    << "  \"nocoop\": " << filter_block(mc.nocoop, "  ");
  const PaperReference& ref = s.reference;
  if (ref.acc_bias_rms_mps2 || ref.att_rms_deg || ref.gyro_bias_rms_radps) {
    o << ",\n  \"paper\": {\"figures\": \"" << json_escape(ref.figures) << "\"";
    auto opt3 = [&](const char* name, const std::optional<Eigen::Vector3d>& v) {
      if (v) o << ", \"" << name << "\": " << triple(*v);
    };
    opt3("acc_bias_rms_mps2", ref.acc_bias_rms_mps2);
    opt3("acc_bias_max_mps2", ref.acc_bias_max_mps2);
    opt3("gyro_bias_rms_radps", ref.gyro_bias_rms_radps);
    opt3("gyro_bias_max_radps", ref.gyro_bias_max_radps);
    opt3("att_rms_deg", ref.att_rms_deg);
    opt3("att_max_deg", ref.att_max_deg);
    o << "}";
  }
  o << "\n}\n";
  return o.str();
}

void write_batch_outputs(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt,
                         const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "runs", ec);
  fs::create_directories(fs::path(dir) / "figures", ec);
  if (ec) throw std::runtime_error("cannot create '" + dir + "': " + ec.message());
  {
    std::ofstream out(dir + "/summary.json");
    if (!out) throw std::runtime_error("cannot write '" + dir + "/summary.json'");
    out << summary_json(s, mc, opt);
  }
  write_consistency_csv(mc, dir + "/consistency.csv");
  for (const RunResult& r : mc.runs) {
    const std::string stem = dir + "/runs/run_" + std::to_string(r.seed);
    write_csv(r.coop_series, stem + "_coop.csv");
    write_csv(r.nocoop_series, stem + "_nocoop.csv");
  }
  if (!mc.runs.empty()) write_figures(s, mc.runs.front(), dir + "/figures");
  write_consistency_figure(s, mc, dir + "/figures/consistency.png");
}

}  // namespace coopnav::sim
