// Reading a recorded IMU log for replay: layout, week, rotation, and every bad line counted.
#include "imu_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "coopnav/gnss/time.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::cli {
namespace {

TEST(ImuLog, ReadsStampsValuesAndWeekFromTheComment) {
  const auto path = coopnav::testing::write_temp_file(
      "coopnav_imu_log_good.csv",
      "# GPS week 2381; IMU sensor frame\n"
      "gpst_tow_s,ax_mps2,ay_mps2,az_mps2,gx_radps,gy_radps,gz_radps,imu_counter_ms\n"
      "408640.9610,-0.1667,-0.0686,9.9145,0.00066,-0.00279,0.00279,3326345\n"
      "408640.9680, 0.5, 0.25, 9.75, 0.001, 0.002, 0.003\r\n");
  const ImuLog log = read_imu_log(path.string(), {});
  EXPECT_EQ(log.gps_week, 2381);
  ASSERT_EQ(log.samples.size(), 2u);
  EXPECT_EQ(log.counters.rejected(), 0u) << log.first_rejection;
  EXPECT_EQ(log.samples[0].t_gps_ns, gnss::gps_time_from_week_tow(2381, 408640.961));
  EXPECT_EQ(log.samples[1].t_gps_ns - log.samples[0].t_gps_ns, 7'000'000);
  EXPECT_DOUBLE_EQ(log.samples[0].specific_force_b_mps2.z(), 9.9145);
  EXPECT_DOUBLE_EQ(log.samples[1].angular_rate_b_radps.y(), 0.002);
  EXPECT_EQ(log.samples[0].sensor_counter, 3326345u);
  EXPECT_EQ(log.samples[1].sensor_counter, 4u);  // no counter column: the line number
}

TEST(ImuLog, RotatesIntoTheBodyFrameAndShiftsTheStamps) {
  const auto path = coopnav::testing::write_temp_file("coopnav_imu_log_rot.csv", "100.0,1,2,3,0.1,0.2,0.3\n");
  ImuLogOptions o;
  o.gps_week = 2000;
  o.time_offset_s = -0.25;
  // Roll 180 deg: the sensor's y and z point the other way in the body frame.
  o.C_bs = sensor_to_body_from_rpy_deg(180.0, 0.0, 0.0);
  const ImuLog log = read_imu_log(path.string(), o);
  ASSERT_EQ(log.samples.size(), 1u);
  EXPECT_EQ(log.samples[0].t_gps_ns, gnss::gps_time_from_week_tow(2000, 99.75));
  EXPECT_NEAR(log.samples[0].specific_force_b_mps2.x(), 1.0, 1e-12);
  EXPECT_NEAR(log.samples[0].specific_force_b_mps2.y(), -2.0, 1e-12);
  EXPECT_NEAR(log.samples[0].specific_force_b_mps2.z(), -3.0, 1e-12);
  // Yaw 90 deg: C_bs is the transpose of the 90 deg heading rotation, so sensor x is body -y.
  const Eigen::Matrix3d C = sensor_to_body_from_rpy_deg(0.0, 0.0, 90.0);
  EXPECT_TRUE((C * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY(), 1e-12)) << C;
}

TEST(ImuLog, EveryBadLineIsCountedByReasonAndNothingGoodIsLost) {
  const auto path = coopnav::testing::write_temp_file("coopnav_imu_log_bad.csv",
                                                      "tow,ax,ay,az,gx,gy,gz\n"
                                                      "10.00,0,0,9.8,0,0,0\n"
                                                      "garbage line\n"
                                                      "10.01,0,0,9.8,0,0\n"        // six fields
                                                      "10.02,0,0,9.8,0,0,0,1,2\n"  // nine fields
                                                      "10.03,0,0,nan,0,0,0\n"      // NaN
                                                      "10.04,0,0,9.8,inf,0,0\n"    // Inf
                                                      "10.05,0,0,9.8,0,0,0x\n"     // trailing junk
                                                      "10.06,0,0,9.8,0,0,0\n"
                                                      "10.06,0,0,9.8,0,0,0\n"  // repeated stamp
                                                      "10.02,0,0,9.8,0,0,0\n"  // backwards
                                                      "\n"
                                                      "10.07,0,0,9.8,0,0,0\n");
  ImuLogOptions o;
  o.gps_week = 2000;
  const ImuLog log = read_imu_log(path.string(), o);
  EXPECT_EQ(log.counters.lines, 13u);
  EXPECT_EQ(log.counters.samples, 3u);
  ASSERT_EQ(log.samples.size(), 3u);
  EXPECT_EQ(log.counters.malformed, 4u);
  EXPECT_EQ(log.counters.non_finite, 2u);
  EXPECT_EQ(log.counters.backwards, 2u);
  EXPECT_EQ(log.first_rejection, "line 3: not 7 or 8 numbers");
  EXPECT_EQ(log.samples[2].t_gps_ns, gnss::gps_time_from_week_tow(2000, 10.07));
}

TEST(ImuLog, MissingFileOrWeekIsAClearError) {
  EXPECT_THROW(read_imu_log("/nonexistent/imu.csv", {}), std::runtime_error);
  const auto path = coopnav::testing::write_temp_file("coopnav_imu_log_noweek.csv", "10.00,0,0,9.8,0,0,0\n");
  try {
    read_imu_log(path.string(), {});
    FAIL() << "a log without a week was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no GPS week"), std::string::npos) << e.what();
  }
}

TEST(ImuLog, ReadsTheRealWalkRecording) {
  const auto dir = testing::shared_data_dir();
  COOPNAV_REQUIRE_DATA(dir, "../shared/data (imu_gnss/ublox_icm_walk)");
  const auto path = *dir / "imu_gnss/ublox_icm_walk/imu_1730_gpst.csv";
  COOPNAV_REQUIRE_DATA(std::filesystem::exists(path) ? std::optional(path) : std::nullopt,
                       "imu_1730_gpst.csv");
  const ImuLog log = read_imu_log(path.string(), {});
  EXPECT_EQ(log.gps_week, 2381);
  EXPECT_GT(log.samples.size(), 19000u);  // ~152 Hz for 134 s
  EXPECT_EQ(log.counters.rejected(), 0u) << log.first_rejection;
  // Static at the start: about 1 g on the sensor's z axis (README).
  EXPECT_NEAR(log.samples.front().specific_force_b_mps2.norm(), 9.9, 0.3);
}

}  // namespace
}  // namespace coopnav::cli
