#include <gtest/gtest.h>

#include "coopnav/vision/pinhole.hpp"

namespace coopnav::vision {
namespace {

PinholeRadtan flea_like() {
  PinholeRadtan c;
  c.fx_px = c.fy_px = 1900.0;
  c.cx_px = 800.0;
  c.cy_px = 600.0;
  c.width_px = 1600;
  c.height_px = 1200;
  c.distortion = {-0.25, 0.08, 1e-4, -2e-4, 0.0};  // strong barrel distortion
  return c;
}

TEST(Pinhole, PixelLosPixelRoundTripBelowMicropixel) {
  const PinholeRadtan cam = flea_like();
  for (double u : {5.0, 400.0, 800.0, 1333.3, 1595.0}) {
    for (double v : {5.0, 300.0, 600.0, 1190.0}) {
      const Eigen::Vector3d los = los_from_pixel(cam, {u, v});
      EXPECT_NEAR(los.norm(), 1.0, 1e-12);
      const auto back = pixel_from_los(cam, los);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x(), u, 1e-6);
      EXPECT_NEAR(back->y(), v, 1e-6);
    }
  }
}

TEST(Pinhole, PrincipalPointIsBoresightAndBehindIsRejected) {
  const PinholeRadtan cam = flea_like();
  const Eigen::Vector3d los = los_from_pixel(cam, {cam.cx_px, cam.cy_px});
  EXPECT_NEAR(los.z(), 1.0, 1e-12);
  EXPECT_FALSE(pixel_from_los(cam, {0.0, 0.0, -1.0}).has_value());
}

}  // namespace
}  // namespace coopnav::vision
