#include "coopnav/estimator/imu_grade.hpp"

#include <gtest/gtest.h>

namespace coopnav::estimator {
namespace {

// The paper's Table 1 in SI units (design/paper-notes.md).
TEST(ImuGrade, Table1InSiUnits) {
  const ImuGradeSi s = to_si(ImuGradeDatasheet{});
  EXPECT_NEAR(s.velocity_random_walk_mps_per_sqrt_s, 6.67e-4, 0.01e-4);
  EXPECT_NEAR(s.accel_bias_stability_mps2, 2.94e-4, 0.01e-4);
  EXPECT_NEAR(s.accel_bias_repeatability_mps2, 4.90e-2, 0.01e-2);
  EXPECT_NEAR(s.angular_random_walk_rad_per_sqrt_s, 8.73e-5, 0.01e-5);
  EXPECT_NEAR(s.gyro_bias_stability_radps, 4.85e-5, 0.01e-5);
  EXPECT_NEAR(s.gyro_bias_repeatability_radps, 1.26e-3, 0.01e-3);
}

TEST(ImuGrade, ConversionIsLinear) {
  ImuGradeDatasheet d;
  d.gyro_bias_stability_deg_per_h = 20.0;
  EXPECT_NEAR(to_si(d).gyro_bias_stability_radps, 2.0 * to_si(ImuGradeDatasheet{}).gyro_bias_stability_radps,
              1e-15);
}

}  // namespace
}  // namespace coopnav::estimator
