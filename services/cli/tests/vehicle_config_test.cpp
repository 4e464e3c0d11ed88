// A real vehicle's configuration file: the shipped walk vehicle reads into the filter's
// fields, and every malformed file is refused with the field named.
#include "vehicle_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "coopnav/core/units.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::cli {
namespace {

const std::string kMinimal =
    "vehicle: v1\n"
    "imu:\n"
    "  velocity_random_walk_mps_per_sqrt_s: 1.0e-3\n"
    "  angular_random_walk_rad_per_sqrt_s: 2.0e-4\n"
    "  accel_bias_stability_mps2: 0.005\n"
    "  gyro_bias_stability_radps: 5.0e-5\n";

// The message of the refusal of `text` (empty when it was accepted).
std::string refusal(const std::string& text) {
  const auto path = coopnav::testing::write_temp_file("coopnav_vehicle_bad.yaml", text);
  try {
    (void)load_vehicle_config(path.string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(VehicleConfig, TheShippedWalkVehicleReadsIntoTheFilter) {
  const VehicleConfig v =
      load_vehicle_config(std::string(COOPNAV_SOURCE_DIR) + "/deploy/vehicles/ublox-icm-walk.yaml");
  EXPECT_EQ(v.vehicle, "walker");
  EXPECT_DOUBLE_EQ(v.imu_rate_hz, 152.0);
  EXPECT_DOUBLE_EQ(v.filter.imu.velocity_random_walk_mps_per_sqrt_s, 2.0e-3);
  EXPECT_DOUBLE_EQ(v.filter.imu.gyro_bias_repeatability_radps, 2.0e-3);
  EXPECT_DOUBLE_EQ(v.filter.accel_bias_tau_s, 300.0);
  EXPECT_TRUE(v.filter.bias_estimates_decay);
  EXPECT_DOUBLE_EQ(v.filter.r_antenna_b_m.y(), -0.05);
  EXPECT_NEAR(v.filter.elevation_mask_rad, core::deg_to_rad(10.0), 1e-12);
  EXPECT_TRUE(v.filter.apply_troposphere_model);
  EXPECT_FALSE(v.filter.use_magnetometer);
  EXPECT_TRUE(v.code.gps);
  EXPECT_FALSE(v.code.galileo);
  EXPECT_EQ(v.heading, HeadingSource::course);
  EXPECT_NEAR(v.course_heading_sigma_rad, core::deg_to_rad(15.0), 1e-12);
  // History for the services' pairing waits: 3.5 s of IMU samples.
  EXPECT_GE(v.filter.history_capacity, static_cast<int>(3.5 * 152));
}

TEST(VehicleConfig, TheShippedChiefNamesItsCameraCalibrationAndMounting) {
  // GIVEN the chief's vehicle file, whose camera.calibration is relative to it
  const std::string dir = std::string(COOPNAV_SOURCE_DIR) + "/deploy/vehicles";
  // WHEN it is read
  const VehicleConfig v = load_vehicle_config(dir + "/chief-camera.yaml");
  // THEN the calibration path is resolved beside it, and the mounting counts as given
  EXPECT_EQ(std::filesystem::canonical(v.camera_calibration),
            std::filesystem::canonical(std::string(COOPNAV_SOURCE_DIR) + "/deploy/cameras/chief-cam0.yaml"));
  EXPECT_EQ(v.camera_id, "cam0");
  EXPECT_TRUE(v.camera_mounting_given);
  EXPECT_DOUBLE_EQ(v.filter.r_sc_b_m.x(), 0.12);
  // AND a vehicle without a camera block has neither
  const VehicleConfig walker = load_vehicle_config(dir + "/ublox-icm-walk.yaml");
  EXPECT_TRUE(walker.camera_calibration.empty());
  EXPECT_FALSE(walker.camera_mounting_given);
}

TEST(VehicleConfig, DefaultsWhereTheFileIsSilent) {
  const auto path = coopnav::testing::write_temp_file("coopnav_vehicle_minimal.yaml", kMinimal);
  const VehicleConfig v = load_vehicle_config(path.string());
  EXPECT_EQ(v.heading, HeadingSource::automatic);
  // No turn-on figure: the initial bias sigma is the in-run one.
  EXPECT_DOUBLE_EQ(v.filter.imu.accel_bias_repeatability_mps2, 0.005);
  EXPECT_TRUE(v.filter.r_antenna_b_m.isZero());
  EXPECT_TRUE(v.filter.C_bc.isIdentity(1e-15));
  EXPECT_TRUE(v.code.combine_two_bands);
}

TEST(VehicleConfig, MalformedFilesAreRefusedWithTheField) {
  EXPECT_NE(refusal(kMinimal + "gnss:\n  elevation_mask: 10\n").find("gnss.elevation_mask: unknown field"),
            std::string::npos);
  EXPECT_NE(refusal(kMinimal + "colour: red\n").find("colour: unknown field"), std::string::npos);
  EXPECT_NE(refusal(kMinimal + "gnss:\n  constellations: [gps, galileo]\n").find("one receiver clock"),
            std::string::npos);
  EXPECT_NE(refusal(kMinimal + "gnss:\n  constellations: [glonass]\n").find("gnss.constellations[0]"),
            std::string::npos);
  EXPECT_NE(refusal(kMinimal + "alignment:\n  heading: stars\n").find("alignment.heading"),
            std::string::npos);
  EXPECT_NE(refusal(kMinimal + "gnss:\n  elevation_mask_deg: 95\n").find("gnss.elevation_mask_deg"),
            std::string::npos);
  EXPECT_NE(refusal(kMinimal + "magnetometer:\n  use: false\nalignment:\n  heading: magnetometer\n")
                .find("magnetometer.use is false"),
            std::string::npos);
  EXPECT_NE(refusal(kMinimal + "camera:\n  lever_arm_b_m: [1, 2]\n").find("camera.lever_arm_b_m"),
            std::string::npos);
  EXPECT_NE(refusal("vehicle: v1\n").find("imu: missing"), std::string::npos);
  EXPECT_NE(refusal("imu: {}\n").find("vehicle: missing"), std::string::npos);
  std::string nan = kMinimal;
  nan.replace(nan.find("2.0e-4"), 6, ".nan");
  EXPECT_NE(refusal(nan).find("imu.angular_random_walk_rad_per_sqrt_s"), std::string::npos);
  EXPECT_NE(refusal("vehicle: [unclosed\n").find("not valid YAML"), std::string::npos);
  EXPECT_EQ(refusal(kMinimal), "");
  try {
    (void)load_vehicle_config("/nonexistent/vehicle.yaml");
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
  }
}

}  // namespace
}  // namespace coopnav::cli
