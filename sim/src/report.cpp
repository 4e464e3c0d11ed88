#include "coopnav/sim/report.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace coopnav::sim {
namespace {

using Json = nlohmann::ordered_json;  // keys in the order written, as the schema lists them

// A vector as [x, y, z]; a non-finite component is written as null (nlohmann's rule for NaN and
// infinity), never as the invalid token nan.
Json triple(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json error_block(const FilterErrors& e, bool rms) {
  const auto pick = [rms](const ErrorStats& s) { return triple(rms ? s.rms : s.max); };
  return Json{{"acc_bias_mps2", pick(e.acc_bias_mps2)},
              {"gyro_bias_radps", pick(e.gyro_bias_radps)},
              {"att_deg", pick(e.att_deg)}};
}

Json band(const ChiSquareBand& b) { return Json::array({b.lower, b.upper}); }

// ANEES and NIS against their 95 % chi-square bands (consistency.hpp).
Json consistency_block(const ConsistencySummary& c) {
  auto anees = [](const AneesSummary& a) {
    return Json{{"states", a.states},
                {"runs", a.runs},
                {"band", band(a.band)},
                {"final", a.final_anees},
                {"final_inside", a.band.contains(a.final_anees)},
                {"mean", a.mean_anees},
                {"fraction_inside", a.fraction_inside}};
  };
  auto nis = [](const NisSummary& n) {
    return Json{{"rows", n.rows},       {"per_row", n.per_row},
                {"band", band(n.band)}, {"inside", n.band.contains(n.per_row)},
                {"epochs", n.epochs},   {"fraction_inside", n.fraction_inside}};
  };
  return Json{{"from_s", c.from_s},
              {"bias_anees", anees(c.bias)},
              {"attitude_anees", anees(c.attitude)},
              {"cooperative_nis", nis(c.cooperative)},
              {"gnss_nis", nis(c.gnss)}};
}

// DIR/consistency.csv: ANEES of both filters over time with the band for the number of runs
// (scripts/plot draws figures/consistency.png from it).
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

Json filter_block(const Aggregate& a) {
  const FilterErrors& m = a.mean;
  Json j;
  j["rms"] = error_block(m, true);
  j["max"] = error_block(m, false);
  j["rms_spread"] = error_block(a.spread, true);
  j["max_spread"] = error_block(a.spread, false);
  j["mean_final_nees_biases"] = m.final_nees;
  j["consistency"] = consistency_block(a.consistency);
  j["fused_total"] = {{"cooperative", m.cooperative_fused},
                      {"pseudorange", m.pseudorange_fused},
                      {"magnetometer", m.magnetometer_fused}};
  j["rejected_total"] = {{"cooperative", m.cooperative_rejected},
                         {"pseudorange", m.pseudorange_rejected},
                         {"magnetometer", m.magnetometer_rejected}};
  j["cdgnss_baselines"] = {
      {"fixed", m.cdgnss_fixed}, {"float", m.cdgnss_float}, {"dropped", m.cdgnss_dropped}};
  j["camera"] = {{"frames", m.camera_frames},         {"measured", m.camera_measured},
                 {"missed", m.camera_missed},         {"pixel_rms_px", m.camera_pixel_rms_px},
                 {"pixel_nees", m.camera_pixel_nees}, {"los_rms_deg", m.camera_los_rms_deg}};
  j["rejected_by_reason"] = Json::object();
  for (const auto& [key, count] : m.rejected_by_reason) j["rejected_by_reason"][key] = count;
  return j;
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

// The first run's trajectories for evo (TUM, all three in the scenario origin's NED frame) and
// rtkplot (.pos, the two filters).
void write_trajectories(const Scenario& s, const RunResult& run, const std::string& stem) {
  services::TrajectoryOptions o;
  o.file.append = false;  // a batch run's outputs replace the previous run's
  o.tum_origin = core::Geodetic{s.origin.lat_rad, s.origin.lon_rad, s.origin.height_m};
  o.program = "coopnav sim";
  auto write = [&](const std::vector<services::TrajectorySample>& samples, const std::string& name,
                   services::TrajectoryFormat f) {
    o.format = f;
    services::TrajectoryWriter w(stem + "_" + name, o);
    for (const auto& t : samples) w.write(t);
    w.flush();
    if (w.file().stats().write_failures > 0)
      throw std::runtime_error("cannot write '" + w.file().path() + "': " + w.file().stats().last_error);
  };
  write(run.coop_trajectory, "coop.tum", services::TrajectoryFormat::tum);
  write(run.nocoop_trajectory, "nocoop.tum", services::TrajectoryFormat::tum);
  write(run.truth_trajectory, "truth.tum", services::TrajectoryFormat::tum);
  write(run.coop_trajectory, "coop.pos", services::TrajectoryFormat::pos);
  write(run.nocoop_trajectory, "nocoop.pos", services::TrajectoryFormat::pos);
}

}  // namespace

std::string summary_json(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt) {
  Json j;
  j["schema"] = "coopnav.sim.summary/1";
  j["scenario"] = s.name;
  j["description"] = s.description;
  j["runs"] = mc.runs.size();
  j["fidelity"] = to_string(opt.fidelity);
  j["duration_s"] = opt.duration_s > 0 ? std::min(opt.duration_s, s.duration_s) : s.duration_s;
  j["rms_from_s"] = s.rms_from_s;
  j["first_seed"] = s.seed;
  j["wall_time_s"] = mc.wall_time_s;
  j["coop"] = filter_block(mc.coop);
  j["nocoop"] = filter_block(mc.nocoop);
  const PaperReference& ref = s.reference;
  if (ref.acc_bias_rms_mps2 || ref.att_rms_deg || ref.gyro_bias_rms_radps) {
    Json p;
    p["figures"] = ref.figures;
    auto opt3 = [&](const char* name, const std::optional<Eigen::Vector3d>& v) {
      if (v) p[name] = triple(*v);
    };
    opt3("acc_bias_rms_mps2", ref.acc_bias_rms_mps2);
    opt3("acc_bias_max_mps2", ref.acc_bias_max_mps2);
    opt3("gyro_bias_rms_radps", ref.gyro_bias_rms_radps);
    opt3("gyro_bias_max_radps", ref.gyro_bias_max_radps);
    opt3("att_rms_deg", ref.att_rms_deg);
    opt3("att_max_deg", ref.att_max_deg);
    j["paper"] = std::move(p);
  }
  // Invalid UTF-8 in a scenario's text becomes U+FFFD rather than an exception or invalid JSON.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void write_batch_outputs(const Scenario& s, const MonteCarloResult& mc, const RunOptions& opt,
                         const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "runs", ec);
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
  if (!mc.runs.empty()) {
    write_trajectories(s, mc.runs.front(), dir + "/runs/run_" + std::to_string(mc.runs.front().seed));
  }
}

}  // namespace coopnav::sim
