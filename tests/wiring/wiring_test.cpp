// First real use of each third-party library the project builds on.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <opencv2/imgproc.hpp>

#include "coopnav/v1/common.pb.h"

namespace {

TEST(Wiring, EigenSolvesALinearSystem) {
  Eigen::Matrix3d a;
  a << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::Vector3d x_true(1.0, -2.0, 0.5);
  const Eigen::Vector3d x = a.ldlt().solve(a * x_true);
  EXPECT_LT((x - x_true).norm(), 1e-12);
}

TEST(Wiring, OpenCvFindsTheCentroidOfADrawnDisc) {
  cv::Mat image(200, 200, CV_8UC1, cv::Scalar(20));
  cv::circle(image, cv::Point(120, 70), 6, cv::Scalar(220), cv::FILLED);
  cv::Mat labels, stats, centroids;
  cv::Mat mask;
  cv::threshold(image, mask, 100, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids);
  ASSERT_EQ(n, 2);  // background + disc
  EXPECT_NEAR(centroids.at<double>(1, 0), 120.0, 1e-9);
  EXPECT_NEAR(centroids.at<double>(1, 1), 70.0, 1e-9);
}

TEST(Wiring, GeographicLibGeodesicAndLocalFrame) {
  // Inverse geodesic JFK -> LHR from GeographicLib's documentation: 5551.759 km.
  double s12_m = 0.0;
  GeographicLib::Geodesic::WGS84().Inverse(40.6, -73.8, 51.6, -0.5, s12_m);
  EXPECT_NEAR(s12_m / 1000.0, 5551.759, 1e-3);
  const GeographicLib::LocalCartesian enu(40.8, 14.2, 20.0);
  double lat = 0, lon = 0, h = 0;
  enu.Reverse(100.0, -20.0, 40.0, lat, lon, h);
  double e = 0, n = 0, u = 0;
  enu.Forward(lat, lon, h, e, n, u);
  EXPECT_NEAR(e, 100.0, 1e-8);
  EXPECT_NEAR(n, -20.0, 1e-8);
  EXPECT_NEAR(u, 40.0, 1e-8);
}

TEST(Wiring, ProtobufRoundTrip) {
  coopnav::v1::Header h;
  h.set_schema(coopnav::v1::SCHEMA_VERSION_1);
  h.set_vehicle("deputy1");
  h.set_t_gps_ns(1'400'000'000'123'456'789LL);
  h.set_seq(42);
  const std::string bytes = h.SerializeAsString();
  coopnav::v1::Header back;
  ASSERT_TRUE(back.ParseFromString(bytes));
  EXPECT_EQ(back.vehicle(), "deputy1");
  EXPECT_EQ(back.t_gps_ns(), 1'400'000'000'123'456'789LL);
  EXPECT_EQ(back.seq(), 42u);
  EXPECT_FALSE(back.ParseFromString(std::string("\xff\xff\xff", 3)));  // garbage is rejected
}

}  // namespace
