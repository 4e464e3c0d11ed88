#include "coopnav/vision/calibration_io.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace coopnav::vision {
namespace {

class Calibration : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = std::filesystem::temp_directory_path() /
                               ("coopnav_calib_" + std::to_string(::getpid()) + "_" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  template <typename Fn>
  void expect_field_error(Fn&& fn, const std::string& field) {
    try {
      fn();
      ADD_FAILURE() << "accepted a file with a bad " << field;
    } catch (const CalibrationError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos);
    }
  }
};

const char* kOpenCv = R"(%YAML:1.0
---
image_width: 1600
image_height: 1200
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.9e+03, 0., 8.0e+02, 0., 1.905e+03, 6.0e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.25, 0.08, 1.0e-04, -2.0e-04, 0.01 ]
C_bc: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0., 1., 0., 0., 0., 1., 1., 0., 0. ]
r_sc_b_m: [ 0.1, 0.0, -0.05 ]
time_offset_s: 0.0125
)";

const char* kRos = R"(image_width: 2448
image_height: 2048
camera_name: blackfly
camera_matrix:
  rows: 3
  cols: 3
  data: [2600.5, 0, 1224.2, 0, 2601.5, 1023.8, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.12, 0.05, 0.0002, 0.0001, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [2600.5, 0, 1224.2, 0, 0, 2601.5, 1023.8, 0, 0, 0, 1, 0]
)";

const char* kKalibr = R"(cam0:
  T_cam_imu:
  - [0.0, 1.0, 0.0, 0.02]
  - [0.0, 0.0, 1.0, -0.01]
  - [1.0, 0.0, 0.0, -0.15]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: []
  camera_model: pinhole
  distortion_coeffs: [-0.01, 0.004, -0.002, 0.0005]
  distortion_model: equidistant
  intrinsics: [458.6, 457.3, 367.2, 248.4]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
  timeshift_cam_imu: -0.0031
)";

TEST_F(Calibration, ReadsOpenCvFileStorage) {
  const auto path = write("opencv.yaml", kOpenCv);
  EXPECT_EQ(detect_calibration_format(path), CalibrationFormat::opencv_yaml);
  const CameraModel c = read_calibration(path);
  EXPECT_DOUBLE_EQ(c.fx_px, 1900.0);
  EXPECT_DOUBLE_EQ(c.fy_px, 1905.0);
  EXPECT_DOUBLE_EQ(c.cy_px, 600.0);
  EXPECT_EQ(c.width_px, 1600);
  EXPECT_EQ(c.distortion_model, DistortionModel::radtan);
  EXPECT_DOUBLE_EQ(c.distortion[4], 0.01);
  EXPECT_TRUE(c.extrinsics_from_file);
  EXPECT_DOUBLE_EQ(c.r_sc_b_m.z(), -0.05);
  EXPECT_EQ(c.time_offset_ns, 12'500'000);
}

TEST_F(Calibration, ReadsRosCameraInfo) {
  const auto path = write("ros.yaml", kRos);
  EXPECT_EQ(detect_calibration_format(path), CalibrationFormat::ros_camera_info);
  const CameraModel c = read_calibration(path);
  EXPECT_DOUBLE_EQ(c.cx_px, 1224.2);
  EXPECT_EQ(c.height_px, 2048);
  EXPECT_EQ(c.distortion_model, DistortionModel::radtan);
  EXPECT_DOUBLE_EQ(c.distortion[0], -0.12);
  EXPECT_FALSE(c.extrinsics_from_file);
}

TEST_F(Calibration, ReadsKalibrCamchainWithExtrinsicsAndTimeShift) {
  const auto path = write("camchain-imucam.yaml", kKalibr);
  EXPECT_EQ(detect_calibration_format(path), CalibrationFormat::kalibr_camchain);
  const CameraModel c = read_calibration(path);
  EXPECT_EQ(c.distortion_model, DistortionModel::equidistant);
  EXPECT_DOUBLE_EQ(c.distortion[3], 0.0005);
  EXPECT_DOUBLE_EQ(c.fx_px, 458.6);
  EXPECT_EQ(c.width_px, 752);
  EXPECT_EQ(c.time_offset_ns, -3'100'000);
  // p_cam = R p_imu + t; the camera origin maps to 0.
  const Eigen::Vector3d t(0.02, -0.01, -0.15);
  EXPECT_NEAR((c.C_bc_cv * c.r_sc_b_m + t).norm(), 0.0, 1e-12);
  EXPECT_NEAR(c.r_sc_b_m.x(), 0.15, 1e-12);
}

TEST_F(Calibration, MalformedFilesNameTheField) {
  std::string s = kOpenCv;
  expect_field_error(
      [&] { read_opencv_calibration(write("a.yaml", std::string(s).replace(s.find("1.9e+03"), 7, "abc"))); },
      "camera_matrix.data[0]");
  expect_field_error(
      [&] {
        read_opencv_calibration(
            write("b.yaml", std::string(s).replace(s.find("image_width"), 11, "imagewidth")));
      },
      "image_width");
  expect_field_error(
      [&] {
        read_opencv_calibration(write("c.yaml", std::string(s).replace(s.find("cols: 5"), 7, "cols: 6")));
      },
      "distortion_coefficients.data");
  std::string r = kRos;
  expect_field_error(
      [&] {
        read_ros_camera_info(write("d.yaml", std::string(r).replace(r.find("plumb_bob"), 9, "zernike")));
      },
      "distortion_model");
  expect_field_error(
      [&] {
        read_ros_camera_info(
            write("e.yaml", std::string(r).replace(r.find("image_height: 2048"), 18, "image_height: -5")));
      },
      "image_height");
  std::string k = kKalibr;
  expect_field_error(
      [&] {
        read_kalibr_camchain(write("f.yaml", std::string(k).replace(k.find("[752, 480]"), 10, "[752]")));
      },
      "cam0.resolution");
  expect_field_error(
      [&] {
        read_kalibr_camchain(write(
            "g.yaml", std::string(k).replace(k.find("camera_model: pinhole"), 21, "camera_model: omni")));
      },
      "cam0.camera_model");
  expect_field_error(
      [&] {
        read_kalibr_camchain(write("h.yaml", std::string(k).replace(k.find("[1.0, 0.0, 0.0, -0.15]"), 22,
                                                                    "[2.0, 0.0, 0.0, -0.15]")));
      },
      "cam0.T_cam_imu");
  expect_field_error(
      [&] { read_kalibr_camchain(write("i.yaml", std::string(k).replace(k.find("0.0005]"), 7, "]"))); },
      "cam0.distortion_coeffs");
  expect_field_error([&] { read_kalibr_camchain(write("j.yaml", kKalibr), "cam1"); }, "cam1");
  expect_field_error([&] { read_calibration(write("k.yaml", "foo: [1, 2\n")); }, "<yaml>");
  expect_field_error([&] { read_calibration((dir_ / "absent.yaml").string()); }, "<file>");
}

}  // namespace
}  // namespace coopnav::vision
