#include "coopnav/vision/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>

#include "coopnav/vision/azel.hpp"

namespace coopnav::vision {
namespace {

CameraModel flea_radtan() {
  CameraModel c;
  c.fx_px = 1900.0;
  c.fy_px = 1905.0;
  c.cx_px = 801.3;
  c.cy_px = 598.7;
  c.width_px = 1600;
  c.height_px = 1200;
  c.distortion_model = DistortionModel::radtan;
  c.distortion = {-0.25, 0.08, 1e-4, -2e-4, 0.01};  // strong barrel distortion with k3
  return c;
}

CameraModel fisheye() {
  CameraModel c;
  c.fx_px = c.fy_px = 600.0;
  c.cx_px = 640.0;
  c.cy_px = 480.0;
  c.width_px = 1280;
  c.height_px = 960;
  c.distortion_model = DistortionModel::equidistant;
  c.distortion = {0.03, -0.01, 0.004, -0.001, 0.0};
  return c;
}

CameraModel ideal() {
  CameraModel c = flea_radtan();
  c.distortion_model = DistortionModel::none;
  c.distortion = {};
  return c;
}

class EveryModel : public ::testing::TestWithParam<int> {
 protected:
  CameraModel cam() const { return GetParam() == 0 ? flea_radtan() : GetParam() == 1 ? fisheye() : ideal(); }
};

TEST_P(EveryModel, PixelLosPixelRoundTripBelowMicropixel) {
  const CameraModel c = cam();
  double worst = 0.0;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      const Eigen::Vector2d px(c.width_px * (0.002 + 0.996 * i / 20.0),
                               c.height_px * (0.002 + 0.996 * j / 20.0));
      const auto los = los_from_pixel(c, px);
      ASSERT_TRUE(los.has_value());
      EXPECT_NEAR(los->norm(), 1.0, 1e-12);
      const auto back = pixel_from_los(c, *los);
      ASSERT_TRUE(back.has_value());
      worst = std::max(worst, (*back - px).norm());
    }
  }
  std::printf("[ model %s ] worst round trip %.3e px\n", to_string(c.distortion_model), worst);
  EXPECT_LT(worst, 1e-6);
}

TEST_P(EveryModel, AzElJacobianMatchesFiniteDifferences) {
  const CameraModel c = cam();
  for (const Eigen::Vector2d& px :
       {Eigen::Vector2d(c.cx_px, c.cy_px), Eigen::Vector2d(30.0, 40.0),
        Eigen::Vector2d(c.width_px - 20.0, 100.0), Eigen::Vector2d(500.0, c.height_px - 9.0)}) {
    const auto J = azel_jacobian_wrt_pixel(c, px);
    ASSERT_TRUE(J.has_value());
    const double h = 1e-3;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d d = Eigen::Vector2d::Zero();
      d[k] = h;
      const AzEl p = azel_from_crf(crf_from_cv(*los_from_pixel(c, px + d)));
      const AzEl m = azel_from_crf(crf_from_cv(*los_from_pixel(c, px - d)));
      const double daz = (p.az_rad - m.az_rad) / (2 * h), del = (p.el_rad - m.el_rad) / (2 * h);
      EXPECT_NEAR((*J)(0, k), daz, 1e-6 * std::abs(daz) + 1e-10);
      EXPECT_NEAR((*J)(1, k), del, 1e-6 * std::abs(del) + 1e-10);
    }
  }
}

TEST_P(EveryModel, ProjectionJacobianMatchesFiniteDifferences) {
  const CameraModel c = cam();
  const Eigen::Vector3d los(0.21, -0.13, 0.9);
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(pixel_from_los(c, los, &J).has_value());
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[k] = 1e-6;
    const Eigen::Vector2d num = (*pixel_from_los(c, los + d) - *pixel_from_los(c, los - d)) / 2e-6;
    EXPECT_NEAR((J.col(k) - num).norm(), 0.0, 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModel, ::testing::Values(0, 1, 2));

TEST(CameraModel, ForwardModelMatchesOpenCvProjection) {
  for (const CameraModel& c : {flea_radtan(), fisheye()}) {
    const std::vector<cv::Point3d> pts{{0.3, -0.2, 1.0}, {-0.35, 0.25, 1.0}, {0.01, 0.02, 1.0}};
    std::vector<cv::Point2d> out;
    const cv::Matx33d K(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
    if (c.distortion_model == DistortionModel::radtan) {
      cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                        std::vector<double>(c.distortion.begin(), c.distortion.end()), out);
    } else {
      cv::fisheye::projectPoints(
          pts, out, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
          cv::Vec4d(c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3]));
    }
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto px = pixel_from_los(c, {pts[i].x, pts[i].y, pts[i].z});
      ASSERT_TRUE(px.has_value());
      EXPECT_NEAR(px->x(), out[i].x, 1e-9);
      EXPECT_NEAR(px->y(), out[i].y, 1e-9);
    }
  }
}

TEST(AzEl, PaperCrfConventionIsExplicit) {
  // Boresight: Az = El = 0. Right of boresight (OpenCV +x): Az > 0. Above (OpenCV -y): El > 0.
  const AzEl bore = azel_from_crf(crf_from_cv({0, 0, 1}));
  EXPECT_DOUBLE_EQ(bore.az_rad, 0.0);
  EXPECT_DOUBLE_EQ(bore.el_rad, 0.0);
  EXPECT_NEAR(azel_from_crf(crf_from_cv({1, 0, 1})).az_rad, M_PI / 4, 1e-15);
  EXPECT_NEAR(azel_from_crf(crf_from_cv({0, -1, 1})).el_rad, M_PI / 4, 1e-15);
  const AzEl a{0.3, -0.2};
  const AzEl b = azel_from_crf(crf_from_azel(a));
  EXPECT_NEAR(b.az_rad, a.az_rad, 1e-15);
  EXPECT_NEAR(b.el_rad, a.el_rad, 1e-15);
  EXPECT_NEAR((cv_from_crf(crf_from_cv({1, 2, 3})) - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 0.0);
}

TEST(AzEl, CovarianceUsesFullModelNotFocalLength) {
  const CameraModel c = flea_radtan();
  const Eigen::Matrix2d cov_px = Eigen::Matrix2d::Identity() * 0.25;
  const auto centre = azel_from_pixel(c, {c.cx_px, c.cy_px}, cov_px);
  const auto corner = azel_from_pixel(c, {20.0, 20.0}, cov_px);
  ASSERT_TRUE(centre && corner);
  EXPECT_NEAR(std::sqrt(centre->cov_rad2(0, 0)), 0.5 / c.fx_px, 1e-9);
  // Barrel distortion compresses the corner: a pixel there spans a larger angle than a pixel of an
  // ideal camera looking along the same LOS.
  const auto ideal_px = pixel_from_los(ideal(), corner->los_cv);
  ASSERT_TRUE(ideal_px.has_value());
  const auto undistorted = azel_from_pixel(ideal(), *ideal_px, cov_px);
  ASSERT_TRUE(undistorted.has_value());
  EXPECT_GT(std::sqrt(corner->cov_rad2(0, 0)), 1.1 * std::sqrt(undistorted->cov_rad2(0, 0)));
}

TEST(CameraModel, BadInputGivesNoValue) {
  const CameraModel c = flea_radtan();
  EXPECT_FALSE(los_from_pixel(c, {NAN, 3.0}).has_value());
  EXPECT_FALSE(pixel_from_los(c, {0.0, 0.0, -1.0}).has_value());
  EXPECT_FALSE(pixel_from_los(c, {INFINITY, 0.0, 1.0}).has_value());
  EXPECT_FALSE(azel_from_pixel(c, {1.0, 2.0}, Eigen::Matrix2d::Constant(NAN)).has_value());
  CameraModel bad = c;
  bad.fx_px = -1.0;
  EXPECT_TRUE(validate(bad).has_value());
  EXPECT_FALSE(validate(c).has_value());
}

}  // namespace
}  // namespace coopnav::vision
