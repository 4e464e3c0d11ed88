#include "vehicle_config.hpp"

#include <filesystem>
#include <stdexcept>

#include "coopnav/core/units.hpp"
#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"
#include "coopnav/sim/yaml_reader.hpp"

namespace coopnav::cli {
namespace {

using core::kDeg_rad;

}  // namespace

VehicleConfig load_vehicle_config(const std::string& path) {
  const YAML::Node root = sim::load_yaml_file(path);
  const sim::YamlReader rd(path);
  using sim::child;
  rd.only_keys(root, "", {"vehicle", "description", "imu", "gnss", "magnetometer", "camera", "alignment"});
  VehicleConfig v;
  v.source_file = path;
  v.vehicle = rd.text(root["vehicle"], "vehicle", "", true);
  if (v.vehicle.empty()) rd.fail("vehicle", "must not be empty");
  estimator::FilterConfig& f = v.filter;

  const YAML::Node imu = root["imu"];
  if (!imu) rd.fail("imu", "missing (the IMU's noise and bias model)");
  rd.only_keys(imu, "imu",
               {"rate_hz", "velocity_random_walk_mps_per_sqrt_s", "angular_random_walk_rad_per_sqrt_s",
                "accel_bias_stability_mps2", "accel_bias_repeatability_mps2", "gyro_bias_stability_radps",
                "gyro_bias_repeatability_radps", "bias_correlation_time_s", "bias_estimates_decay"});
  v.imu_rate_hz = rd.positive(imu["rate_hz"], "imu.rate_hz", 100.0);
  auto required_positive = [&](const char* key) {
    const std::string field = std::string("imu.") + key;
    const double x = rd.number(imu[key], field, 0.0, true);
    if (x <= 0.0) rd.fail(field, "must be > 0");
    return x;
  };
  f.imu.velocity_random_walk_mps_per_sqrt_s = required_positive("velocity_random_walk_mps_per_sqrt_s");
  f.imu.angular_random_walk_rad_per_sqrt_s = required_positive("angular_random_walk_rad_per_sqrt_s");
  f.imu.accel_bias_stability_mps2 = required_positive("accel_bias_stability_mps2");
  f.imu.gyro_bias_stability_radps = required_positive("gyro_bias_stability_radps");
  // Without a turn-on figure the initial bias sigma is the in-run one.
  f.imu.accel_bias_repeatability_mps2 =
      rd.positive(imu["accel_bias_repeatability_mps2"], "imu.accel_bias_repeatability_mps2",
                  f.imu.accel_bias_stability_mps2);
  f.imu.gyro_bias_repeatability_radps =
      rd.positive(imu["gyro_bias_repeatability_radps"], "imu.gyro_bias_repeatability_radps",
                  f.imu.gyro_bias_stability_radps);
  f.accel_bias_tau_s = f.gyro_bias_tau_s =
      rd.positive(imu["bias_correlation_time_s"], "imu.bias_correlation_time_s", 600.0);
  f.bias_estimates_decay = rd.boolean(imu["bias_estimates_decay"], "imu.bias_estimates_decay", false);
  // Live measurements arrive after the IMU by the services' pairing waits: keep history for them.
  f.history_horizon_ns = 3'000'000'000;
  f.history_capacity = static_cast<int>(3.5 * v.imu_rate_hz) + 16;

  const YAML::Node g = root["gnss"];
  rd.only_keys(g, "gnss",
               {"antenna_lever_arm_b_m", "elevation_mask_deg", "pseudorange_sigma_zenith_m",
                "pseudorange_sigma_elevation_m", "constellations", "min_cn0_dbhz", "combine_two_bands",
                "troposphere_model"});
  f.r_antenna_b_m =
      rd.vec3(child(g, "antenna_lever_arm_b_m"), "gnss.antenna_lever_arm_b_m", Eigen::Vector3d::Zero());
  const double mask_deg = rd.number(child(g, "elevation_mask_deg"), "gnss.elevation_mask_deg", 10.0);
  if (mask_deg < 0.0 || mask_deg >= 90.0) rd.fail("gnss.elevation_mask_deg", "must be in [0, 90)");
  f.elevation_mask_rad = mask_deg * kDeg_rad;
  f.pseudorange_sigma_zenith_m =
      rd.positive(child(g, "pseudorange_sigma_zenith_m"), "gnss.pseudorange_sigma_zenith_m", 1.5);
  f.pseudorange_sigma_elevation_m =
      rd.positive(child(g, "pseudorange_sigma_elevation_m"), "gnss.pseudorange_sigma_elevation_m", 1.0);
  f.apply_troposphere_model = rd.boolean(child(g, "troposphere_model"), "gnss.troposphere_model", true);
  v.code.min_cn0_dbhz = rd.number(child(g, "min_cn0_dbhz"), "gnss.min_cn0_dbhz", 25.0);
  v.code.combine_two_bands = rd.boolean(child(g, "combine_two_bands"), "gnss.combine_two_bands", true);
  const YAML::Node systems = child(g, "constellations");
  if (systems && !systems.IsNull()) {
    if (!systems.IsSequence() || systems.size() == 0)
      rd.fail("gnss.constellations", "expected a list such as [gps]");
    v.code.gps = v.code.galileo = v.code.beidou = v.code.qzss = false;
    for (std::size_t i = 0; i < systems.size(); ++i) {
      const std::string field = "gnss.constellations[" + std::to_string(i) + "]";
      const std::string s = rd.text(systems[i], field, "", true);
      if (s == "gps")
        v.code.gps = true;
      else if (s == "galileo")
        v.code.galileo = true;
      else if (s == "beidou")
        v.code.beidou = true;
      else if (s == "qzss")
        v.code.qzss = true;
      else
        rd.fail(field, "expected gps, galileo, beidou or qzss, got '" + s + "'");
    }
    // The filter has one receiver clock: a second constellation's inter-system bias would
    // enter its pseudoranges as an error of metres.
    if (static_cast<int>(v.code.gps) + v.code.galileo + v.code.beidou + v.code.qzss > 1)
      rd.fail("gnss.constellations", "one constellation (the filter has one receiver clock)");
  }

  const YAML::Node mag = root["magnetometer"];
  rd.only_keys(mag, "magnetometer", {"declination_deg", "use"});
  f.magnetic_declination_rad =
      rd.number(child(mag, "declination_deg"), "magnetometer.declination_deg", 0.0) * kDeg_rad;

  f.use_magnetometer = rd.boolean(child(mag, "use"), "magnetometer.use", true);

  const YAML::Node cam = root["camera"];
  rd.only_keys(cam, "camera", {"lever_arm_b_m", "euler_321_deg", "calibration", "id"});
  const auto given = [&](const char* key) {
    const YAML::Node n = child(cam, key);
    return n && !n.IsNull();
  };
  v.camera_mounting_given = given("lever_arm_b_m") || given("euler_321_deg");
  v.camera_id = rd.text(child(cam, "id"), "camera.id", "cam0");
  if (const std::string cal = rd.text(child(cam, "calibration"), "camera.calibration", ""); !cal.empty()) {
    const std::filesystem::path p(cal);
    v.camera_calibration = p.is_absolute() ? cal : (std::filesystem::path(path).parent_path() / p).string();
  }
  sim::CooperativeSetup mount;  // the same mounting convention as a scenario's
  mount.r_sc_b_m = rd.vec3(child(cam, "lever_arm_b_m"), "camera.lever_arm_b_m", Eigen::Vector3d::Zero());
  mount.camera_euler_321_deg =
      rd.vec3(child(cam, "euler_321_deg"), "camera.euler_321_deg", Eigen::Vector3d::Zero());
  f.C_bc = sim::camera_C_bc(mount);
  f.r_sc_b_m = mount.r_sc_b_m;

  const YAML::Node al = root["alignment"];
  rd.only_keys(al, "alignment", {"heading", "course_min_speed_mps", "course_heading_sigma_deg"});
  const std::string heading = rd.text(child(al, "heading"), "alignment.heading", "auto");
  if (heading == "auto")
    v.heading = HeadingSource::automatic;
  else if (heading == "cooperative")
    v.heading = HeadingSource::cooperative;
  else if (heading == "magnetometer")
    v.heading = HeadingSource::magnetometer;
  else if (heading == "course")
    v.heading = HeadingSource::course;
  else
    rd.fail("alignment.heading", "expected auto, cooperative, magnetometer or course, got '" + heading + "'");
  if (v.heading == HeadingSource::magnetometer && !f.use_magnetometer)
    rd.fail("alignment.heading", "magnetometer, but magnetometer.use is false");
  v.course_min_speed_mps =
      rd.positive(child(al, "course_min_speed_mps"), "alignment.course_min_speed_mps", 0.8);
  v.course_heading_sigma_rad =
      rd.positive(child(al, "course_heading_sigma_deg"), "alignment.course_heading_sigma_deg", 15.0) *
      kDeg_rad;
  return v;
}

}  // namespace coopnav::cli
