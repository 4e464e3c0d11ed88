// Where to look for a deputy: its pixel predicted from the CDGNSS baseline and the attitude
// estimate, the pixel covariance from theirs, and a window from the 3-sigma ellipse and the
// deputy's expected size.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "coopnav/vision/camera_model.hpp"
#include "coopnav/vision/detector.hpp"

namespace coopnav::vision {

struct DeputyPrediction {
  int deputy_id = 0;
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();  // CDGNSS baseline chief -> deputy
  Eigen::Matrix3d P_r_sd_ned_m2 = Eigen::Matrix3d::Identity() * 1e-4;
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  // v_ned = q_nb * v_body (the paper's C_b^n)
  Eigen::Matrix3d P_att_rad2 = Eigen::Matrix3d::Identity() * 1e-6;  // attitude error rho (NED), eq. 6
  double span_m = 0.65;                                             // deputy size, rotor tip to tip
};

struct SearchWindow {
  std::string error;  // empty when the prediction was usable
  Eigen::Vector2d predicted_px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();
  double expected_size_px = 0.0;
  double range_m = 0.0;
  PixelWindow window;  // clipped to the image
  bool in_view = false;
  bool ok() const { return error.empty(); }
};

// r_cd^c = C_b^c (C_n^b r_sd^n - r_sc^b) (eq. 5 without normalisation) projected through the full
// model; covariance J_r P_r J_r^T + J_rho P_rho J_rho^T with C_n^b(true) = C_n^b (I - [rho x]).
// Half size per axis: sigma_scale * sigma + expected size + margin, at least min_half_px.
SearchWindow predict_search_window(const CameraModel& cam, const DeputyPrediction& prediction,
                                   double sigma_scale = 3.0, int min_half_px = 16);

}  // namespace coopnav::vision
