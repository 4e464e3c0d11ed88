#include "coopnav/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coopnav/core/units.hpp"
#include "coopnav/sim/formation.hpp"
#include "coopnav/sim/yaml_reader.hpp"

namespace coopnav::sim {
namespace {

using core::kDeg_rad;

constexpr int kMaxFormationSlots = 64;

std::shared_ptr<const Path> read_path(const YamlReader& rd, const YAML::Node& n, const std::string& field,
                                      const std::map<std::string, std::shared_ptr<const Path>>& known,
                                      double t0_heading_of_chief_rad) {
  if (!n || !n.IsMap()) rd.fail(field, "expected a map with 'kind'");
  const std::string kind = rd.text(child(n, "kind"), field + ".kind", "", true);
  const double altitude_m = rd.number(child(n, "altitude_m"), field + ".altitude_m", 20.0);
  if (kind == "line" || kind == "zigzag" || kind == "static") {
    LineParams p;
    p.r0_ned_m =
        rd.vec3(child(n, "start_ned_m"), field + ".start_ned_m", Eigen::Vector3d(0.0, 0.0, -altitude_m));
    p.course_rad = rd.number(child(n, "course_deg"), field + ".course_deg", 90.0) * kDeg_rad;
    p.speed_mps = kind == "static" ? 0.0 : rd.number(child(n, "speed_mps"), field + ".speed_mps", 5.0);
    const double default_amplitude = kind == "zigzag" ? 20.0 : 0.0;
    const double default_period = kind == "zigzag" ? 40.0 : 60.0;
    p.lateral_amplitude_m = kind == "static" ? 0.0
                                             : rd.number(child(n, "lateral_amplitude_m"),
                                                         field + ".lateral_amplitude_m", default_amplitude);
    p.lateral_period_s =
        rd.positive(child(n, "lateral_period_s"), field + ".lateral_period_s", default_period);
    p.heading0_rad =
        rd.number(child(n, "heading_deg"), field + ".heading_deg", p.course_rad / kDeg_rad) * kDeg_rad;
    p.heading_period_s = rd.number(child(n, "heading_period_s"), field + ".heading_period_s", 0.0);
    if (p.heading_period_s < 0.0) rd.fail(field + ".heading_period_s", "must be >= 0 (0 = constant heading)");
    p.pitch_amplitude_rad =
        rd.number(child(n, "pitch_amplitude_deg"), field + ".pitch_amplitude_deg", 0.0) * kDeg_rad;
    p.pitch_period_s = rd.positive(child(n, "pitch_period_s"), field + ".pitch_period_s", 50.0);
    p.roll_amplitude_rad =
        rd.number(child(n, "roll_amplitude_deg"), field + ".roll_amplitude_deg", 0.0) * kDeg_rad;
    p.roll_period_s = rd.positive(child(n, "roll_period_s"), field + ".roll_period_s", 35.0);
    return make_line(p);
  }
  if (kind == "circle") {
    CircleParams p;
    p.centre_ned_m =
        rd.vec3(child(n, "centre_ned_m"), field + ".centre_ned_m", Eigen::Vector3d(0.0, 0.0, -altitude_m));
    p.radius_m = rd.positive(child(n, "radius_m"), field + ".radius_m", 50.0);
    p.period_s = rd.positive(child(n, "period_s"), field + ".period_s", 120.0);
    p.phase0_rad = rd.number(child(n, "phase_deg"), field + ".phase_deg", 0.0) * kDeg_rad;
    if (child(n, "heading_deg")) {
      p.fixed_heading = true;
      p.heading_rad = rd.number(child(n, "heading_deg"), field + ".heading_deg", 0.0) * kDeg_rad;
    }
    return make_circle(p);
  }
  if (kind == "formation" || kind == "offset") {
    const std::string of = rd.text(child(n, "of"), field + ".of", "", true);
    const auto base = known.find(of);
    if (base == known.end()) rd.fail(field + ".of", "unknown vehicle '" + of + "' (define it earlier)");
    Eigen::Vector3d offset;
    if (kind == "offset") {
      offset = rd.vec3(child(n, "offset_ned_m"), field + ".offset_ned_m", Eigen::Vector3d::Zero());
    } else {
      FormationGeometry g;
      g.range_m = rd.positive(child(n, "range_m"), field + ".range_m", 100.0);
      g.elevation_rad = rd.number(child(n, "elevation_deg"), field + ".elevation_deg", 0.0) * kDeg_rad;
      g.centre_angle_rad = rd.number(child(n, "centre_deg"), field + ".centre_deg", 0.0) * kDeg_rad;
      g.separation_rad = rd.number(child(n, "separation_deg"), field + ".separation_deg", 0.0) * kDeg_rad;
      const int slots = static_cast<int>(rd.number(child(n, "slots"), field + ".slots", 1.0));
      const int slot = static_cast<int>(rd.number(child(n, "slot"), field + ".slot", 0.0));
      if (slots < 1 || slots > kMaxFormationSlots)
        rd.fail(field + ".slots", "must be in [1, " + std::to_string(kMaxFormationSlots) + "]");
      if (slot < 0 || slot >= slots) rd.fail(field + ".slot", "must be in [0, slots)");
      // The formation is set at the initial heading and kept in NED: deputies fly parallel.
      offset = deputy_offsets_ned_m(g, t0_heading_of_chief_rad, slots)[static_cast<std::size_t>(slot)];
    }
    return make_offset(base->second, offset);
  }
  if (kind == "fixed") {
    LineParams p;
    p.r0_ned_m = rd.vec3(child(n, "position_ned_m"), field + ".position_ned_m", Eigen::Vector3d::Zero());
    p.heading0_rad = rd.number(child(n, "heading_deg"), field + ".heading_deg", 0.0) * kDeg_rad;
    return make_line(p);
  }
  rd.fail(field + ".kind",
          "unknown kind '" + kind + "' (line, zigzag, static, circle, formation, offset, fixed)");
}

}  // namespace

const VehicleSpec& Scenario::chief() const {
  for (const auto& v : vehicles) {
    if (v.role == Role::chief) return v;
  }
  throw std::runtime_error(name + ": no chief vehicle");
}

bool VehicleSpec::present_at(double t_s) const {
  // Epoch times are sums of 1/rate: a join or leave on the grid must not miss its epoch by rounding.
  constexpr double kGridTolerance_s = 1e-6;
  return t_s >= join_s - kGridTolerance_s && t_s < leave_s - kGridTolerance_s;
}

std::vector<const VehicleSpec*> Scenario::deputies() const {
  std::vector<const VehicleSpec*> out;
  for (const auto& v : vehicles) {
    if (v.role == Role::deputy) out.push_back(&v);
  }
  return out;
}

Scenario load_scenario(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  const YamlReader rd(path);
  if (!root.IsMap()) rd.fail("(top level)", "expected a map");
  Scenario s;
  s.source_file = path;
  s.name = rd.text(child(root, "name"), "name", "", true);
  s.description = rd.text(child(root, "description"), "description", "");
  if (const auto a = child(root, "assumptions")) {
    if (!a.IsSequence()) rd.fail("assumptions", "expected a list of text");
    for (const auto& item : a) s.assumptions.push_back(item.as<std::string>());
  }
  const auto origin = child(root, "origin");
  s.origin.lat_rad = rd.number(child(origin, "lat_deg"), "origin.lat_deg", 40.85) * kDeg_rad;
  s.origin.lon_rad = rd.number(child(origin, "lon_deg"), "origin.lon_deg", 14.25) * kDeg_rad;
  s.origin.height_m = rd.number(child(origin, "height_m"), "origin.height_m", 0.0);
  if (std::abs(s.origin.lat_rad) > 85.0 * kDeg_rad) rd.fail("origin.lat_deg", "must be within +-85 deg");
  const auto start = child(root, "start");
  s.gps_week = static_cast<int>(rd.number(child(start, "gps_week"), "start.gps_week", s.gps_week));
  s.start_tow_s = rd.number(child(start, "tow_s"), "start.tow_s", s.start_tow_s);
  s.duration_s = rd.positive(child(root, "duration_s"), "duration_s", s.duration_s);
  s.rms_from_s = rd.number(child(root, "rms_from_s"), "rms_from_s", std::min(60.0, 0.2 * s.duration_s));
  if (s.rms_from_s < 0.0 || s.rms_from_s >= s.duration_s) rd.fail("rms_from_s", "must be in [0, duration_s)");
  s.seed = static_cast<std::uint64_t>(rd.number(child(root, "seed"), "seed", 1.0));

  const auto imu = child(root, "imu");
  s.imu.rate_hz = rd.positive(child(imu, "rate_hz"), "imu.rate_hz", s.imu.rate_hz);
  s.imu.bias_correlation_time_s = rd.positive(child(imu, "bias_correlation_time_s"),
                                              "imu.bias_correlation_time_s", s.imu.bias_correlation_time_s);
  const auto grade = child(imu, "grade");
  auto& g = s.imu.grade;
  g.velocity_random_walk_mps_per_sqrt_h =
      rd.number(child(grade, "velocity_random_walk_mps_per_sqrt_h"),
                "imu.grade.velocity_random_walk_mps_per_sqrt_h", g.velocity_random_walk_mps_per_sqrt_h);
  g.accel_bias_stability_mg = rd.number(child(grade, "accel_bias_stability_mg"),
                                        "imu.grade.accel_bias_stability_mg", g.accel_bias_stability_mg);
  g.accel_bias_repeatability_mg =
      rd.number(child(grade, "accel_bias_repeatability_mg"), "imu.grade.accel_bias_repeatability_mg",
                g.accel_bias_repeatability_mg);
  g.angular_random_walk_deg_per_sqrt_h =
      rd.number(child(grade, "angular_random_walk_deg_per_sqrt_h"),
                "imu.grade.angular_random_walk_deg_per_sqrt_h", g.angular_random_walk_deg_per_sqrt_h);
  g.gyro_bias_stability_deg_per_h =
      rd.number(child(grade, "gyro_bias_stability_deg_per_h"), "imu.grade.gyro_bias_stability_deg_per_h",
                g.gyro_bias_stability_deg_per_h);
  g.gyro_bias_repeatability_deg_per_h =
      rd.number(child(grade, "gyro_bias_repeatability_deg_per_h"),
                "imu.grade.gyro_bias_repeatability_deg_per_h", g.gyro_bias_repeatability_deg_per_h);

  const auto mag = child(root, "magnetometer");
  s.magnetometer.rate_hz = rd.positive(child(mag, "rate_hz"), "magnetometer.rate_hz", s.magnetometer.rate_hz);
  s.magnetometer.heading_bias_deg = rd.number(child(mag, "heading_bias_deg"), "magnetometer.heading_bias_deg",
                                              s.magnetometer.heading_bias_deg);
  s.magnetometer.sigma_deg =
      rd.positive(child(mag, "sigma_deg"), "magnetometer.sigma_deg", s.magnetometer.sigma_deg);
  s.magnetometer.filter_sigma_deg = rd.positive(
      child(mag, "filter_sigma_deg"), "magnetometer.filter_sigma_deg", s.magnetometer.filter_sigma_deg);

  const auto gnss = child(root, "gnss");
  s.gnss.nav_file = rd.text(child(gnss, "nav"), "gnss.nav", "rtklib:brdc1820.10n");
  s.gnss.rate_hz = rd.positive(child(gnss, "rate_hz"), "gnss.rate_hz", s.gnss.rate_hz);
  s.gnss.pseudorange_sigma_m =
      rd.positive(child(gnss, "pseudorange_sigma_m"), "gnss.pseudorange_sigma_m", s.gnss.pseudorange_sigma_m);
  s.gnss.elevation_mask_deg =
      rd.number(child(gnss, "elevation_mask_deg"), "gnss.elevation_mask_deg", s.gnss.elevation_mask_deg);
  s.gnss.receiver_clock_drift_mps =
      rd.number(child(gnss, "receiver_clock_drift_mps"), "gnss.receiver_clock_drift_mps",
                s.gnss.receiver_clock_drift_mps);

  const auto coop = child(root, "cooperative");
  s.cooperative.rate_hz = rd.positive(child(coop, "rate_hz"), "cooperative.rate_hz", s.cooperative.rate_hz);
  s.cooperative.cdgnss_sigma_ned_m = rd.vec3(
      child(coop, "cdgnss_sigma_ned_m"), "cooperative.cdgnss_sigma_ned_m", s.cooperative.cdgnss_sigma_ned_m);
  s.cooperative.cdgnss_correlated_sigma_ned_m =
      rd.vec3(child(coop, "cdgnss_correlated_sigma_ned_m"), "cooperative.cdgnss_correlated_sigma_ned_m",
              s.cooperative.cdgnss_correlated_sigma_ned_m);
  s.cooperative.cdgnss_correlation_time_s =
      rd.positive(child(coop, "cdgnss_correlation_time_s"), "cooperative.cdgnss_correlation_time_s",
                  s.cooperative.cdgnss_correlation_time_s);
  s.cooperative.cdgnss_chief_variance_share =
      rd.number(child(coop, "cdgnss_chief_variance_share"), "cooperative.cdgnss_chief_variance_share",
                s.cooperative.cdgnss_chief_variance_share);
  if (s.cooperative.cdgnss_chief_variance_share < 0.0 || s.cooperative.cdgnss_chief_variance_share > 1.0)
    rd.fail("cooperative.cdgnss_chief_variance_share", "must be in [0, 1]");
  s.cooperative.camera_correlated_sigma_deg =
      rd.number(child(coop, "camera_correlated_sigma_deg"), "cooperative.camera_correlated_sigma_deg", 0.0);
  if (s.cooperative.camera_correlated_sigma_deg < 0.0)
    rd.fail("cooperative.camera_correlated_sigma_deg", "must be >= 0");
  s.cooperative.camera_correlation_time_s =
      rd.positive(child(coop, "camera_correlation_time_s"), "cooperative.camera_correlation_time_s",
                  s.cooperative.camera_correlation_time_s);
  s.cooperative.camera_sigma_deg = rd.positive(
      child(coop, "camera_sigma_deg"), "cooperative.camera_sigma_deg", s.cooperative.camera_sigma_deg);
  s.cooperative.r_sc_b_m = rd.vec3(child(coop, "camera_lever_arm_b_m"), "cooperative.camera_lever_arm_b_m",
                                   s.cooperative.r_sc_b_m);
  s.cooperative.camera_euler_321_deg =
      rd.vec3(child(coop, "camera_euler_321_deg"), "cooperative.camera_euler_321_deg",
              s.cooperative.camera_euler_321_deg);
  s.cooperative.camera_misalignment_sigma_deg = rd.number(child(coop, "camera_misalignment_sigma_deg"),
                                                          "cooperative.camera_misalignment_sigma_deg", 0.0);
  if (s.cooperative.camera_misalignment_sigma_deg < 0.0 || s.cooperative.camera_misalignment_sigma_deg > 5.0)
    rd.fail("cooperative.camera_misalignment_sigma_deg", "must be in [0, 5] deg");
  s.cooperative.latency_s = rd.number(child(coop, "latency_s"), "cooperative.latency_s", 0.0);
  if (s.cooperative.latency_s < 0.0 || s.cooperative.latency_s > 1.0)
    rd.fail("cooperative.latency_s", "must be in [0, 1] s");

  const auto filter = child(root, "filter");
  s.filter.inflate_correlated_cooperative_errors =
      rd.boolean(child(filter, "inflate_correlated_cooperative_errors"),
                 "filter.inflate_correlated_cooperative_errors", false);

  const auto vehicles = child(root, "vehicles");
  if (!vehicles || !vehicles.IsSequence() || vehicles.size() == 0)
    rd.fail("vehicles", "expected a non-empty list");
  std::map<std::string, std::shared_ptr<const Path>> known;
  double chief_heading0 = 0.0;
  int chiefs = 0;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const std::string field = "vehicles[" + std::to_string(i) + "]";
    const auto v = vehicles[i];
    VehicleSpec spec;
    spec.id = rd.text(child(v, "id"), field + ".id", "", true);
    const std::string role = rd.text(child(v, "role"), field + ".role", "deputy");
    if (role == "chief") {
      spec.role = Role::chief;
      ++chiefs;
    } else if (role == "deputy") {
      spec.role = Role::deputy;
    } else {
      rd.fail(field + ".role", "expected chief or deputy, got '" + role + "'");
    }
    if (known.count(spec.id)) rd.fail(field + ".id", "duplicate id '" + spec.id + "'");
    spec.path = read_path(rd, child(v, "path"), field + ".path", known, chief_heading0);
    if (child(v, "join_s") || child(v, "leave_s")) {
      if (spec.role == Role::chief)
        rd.fail(field + (child(v, "join_s") ? ".join_s" : ".leave_s"),
                "only a deputy joins or leaves; the chief flies the whole run");
      spec.join_s = rd.number(child(v, "join_s"), field + ".join_s", 0.0);
      if (spec.join_s < 0.0) rd.fail(field + ".join_s", "must be >= 0 s");
      if (child(v, "leave_s")) {
        spec.leave_s = rd.number(child(v, "leave_s"), field + ".leave_s", 0.0);
        if (!(spec.leave_s > spec.join_s)) rd.fail(field + ".leave_s", "must be > join_s");
      }
    }
    if (spec.role == Role::chief) chief_heading0 = spec.path->at(0.0).euler_321_rad.x();
    known[spec.id] = spec.path;
    s.vehicles.push_back(std::move(spec));
  }
  if (chiefs != 1) rd.fail("vehicles", "expected exactly one vehicle with role chief");

  if (const auto ref = child(root, "paper_reference")) {
    s.reference.acc_bias_rms_mps2 =
        rd.optional_vec3(child(ref, "acc_bias_rms_mps2"), "paper_reference.acc_bias_rms_mps2");
    s.reference.acc_bias_max_mps2 =
        rd.optional_vec3(child(ref, "acc_bias_max_mps2"), "paper_reference.acc_bias_max_mps2");
    s.reference.gyro_bias_rms_radps =
        rd.optional_vec3(child(ref, "gyro_bias_rms_radps"), "paper_reference.gyro_bias_rms_radps");
    s.reference.gyro_bias_max_radps =
        rd.optional_vec3(child(ref, "gyro_bias_max_radps"), "paper_reference.gyro_bias_max_radps");
    s.reference.att_rms_deg = rd.optional_vec3(child(ref, "att_rms_deg"), "paper_reference.att_rms_deg");
    s.reference.att_max_deg = rd.optional_vec3(child(ref, "att_max_deg"), "paper_reference.att_max_deg");
    s.reference.figures = rd.text(child(ref, "figures"), "paper_reference.figures", "");
  }
  return s;
}

}  // namespace coopnav::sim
