#include "coopnav/vision/camera_model.hpp"

#include <Eigen/LU>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace coopnav::vision {
namespace {

bool finite(double v) { return std::isfinite(v); }

Eigen::Vector2d distort_radtan(const std::array<double, 5>& d, const Eigen::Vector2d& xn,
                               Eigen::Matrix2d* J) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d out(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (J != nullptr) {
    const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
    const double drdx = 2.0 * x * dradial_dr2, drdy = 2.0 * y * dradial_dr2;
    (*J)(0, 0) = radial + x * drdx + 2.0 * p1 * y + 6.0 * p2 * x;
    (*J)(0, 1) = x * drdy + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 0) = y * drdx + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 1) = radial + y * drdy + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return out;
}

Eigen::Vector2d distort_equidistant(const std::array<double, 5>& d, const Eigen::Vector2d& xn,
                                    Eigen::Matrix2d* J) {
  const double r = xn.norm();
  if (r < 1e-12) {
    if (J != nullptr) J->setIdentity();
    return xn;
  }
  const double th = std::atan(r);
  const double t2 = th * th;
  const double poly = 1.0 + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3])));
  const double th_d = th * poly;
  const double scale = th_d / r;
  if (J != nullptr) {
    const double dthd_dth = 1.0 + t2 * (3.0 * d[0] + t2 * (5.0 * d[1] + t2 * (7.0 * d[2] + t2 * 9.0 * d[3])));
    const double dth_dr = 1.0 / (1.0 + r * r);
    const double dscale_dr = (dthd_dth * dth_dr * r - th_d) / (r * r);
    *J = scale * Eigen::Matrix2d::Identity() + (dscale_dr / r) * (xn * xn.transpose());
  }
  return scale * xn;
}

}  // namespace

const char* to_string(DistortionModel model) {
  switch (model) {
    case DistortionModel::none:
      return "none";
    case DistortionModel::radtan:
      return "radtan";
    case DistortionModel::equidistant:
      return "equidistant";
  }
  return "unknown";
}

std::optional<std::string> validate(const CameraModel& c) {
  if (!finite(c.fx_px) || !finite(c.fy_px) || c.fx_px <= 0.0 || c.fy_px <= 0.0)
    return std::string("focal length must be finite and positive");
  if (!finite(c.cx_px) || !finite(c.cy_px)) return std::string("principal point must be finite");
  if (c.width_px <= 0 || c.height_px <= 0) return std::string("resolution must be positive");
  for (double k : c.distortion)
    if (!finite(k)) return std::string("distortion coefficients must be finite");
  if (!c.C_bc_cv.allFinite() ||
      (c.C_bc_cv * c.C_bc_cv.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      c.C_bc_cv.determinant() < 0.0)
    return std::string("C_bc must be a rotation matrix");
  if (!c.r_sc_b_m.allFinite()) return std::string("lever arm r_sc_b must be finite");
  return std::nullopt;
}

Eigen::Vector2d distort_normalized(const CameraModel& cam, const Eigen::Vector2d& xn, Eigen::Matrix2d* J) {
  switch (cam.distortion_model) {
    case DistortionModel::radtan:
      return distort_radtan(cam.distortion, xn, J);
    case DistortionModel::equidistant:
      return distort_equidistant(cam.distortion, xn, J);
    case DistortionModel::none:
      break;
  }
  if (J != nullptr) J->setIdentity();
  return xn;
}

std::optional<Eigen::Vector3d> los_from_pixel(const CameraModel& cam, const Eigen::Vector2d& pixel) {
  if (!pixel.allFinite()) return std::nullopt;
  const Eigen::Vector2d xd((pixel.x() - cam.cx_px) / cam.fx_px, (pixel.y() - cam.cy_px) / cam.fy_px);
  Eigen::Vector2d xn = xd;
  if (cam.distortion_model != DistortionModel::none) {
    // Wrap stack memory: no allocation per point.
    double in[2] = {pixel.x(), pixel.y()}, out[2] = {0.0, 0.0};
    double K[9] = {cam.fx_px, 0.0, cam.cx_px, 0.0, cam.fy_px, cam.cy_px, 0.0, 0.0, 1.0};
    double D[5] = {cam.distortion[0], cam.distortion[1], cam.distortion[2], cam.distortion[3],
                   cam.distortion[4]};
    const cv::Mat src(1, 1, CV_64FC2, in), K_mat(3, 3, CV_64F, K);
    cv::Mat dst(1, 1, CV_64FC2, out);
    // The default 5 iterations leave up to 0.03 px with strong distortion.
    const cv::TermCriteria tight(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14);
    if (cam.distortion_model == DistortionModel::radtan) {
      cv::undistortPoints(src, dst, K_mat, cv::Mat(1, 5, CV_64F, D), cv::noArray(), cv::noArray(), tight);
    } else {
      cv::fisheye::undistortPoints(src, dst, K_mat, cv::Mat(1, 4, CV_64F, D), cv::noArray(), cv::noArray(),
                                   tight);
    }
    if (std::isfinite(out[0]) && std::isfinite(out[1])) xn = {out[0], out[1]};
    // Newton on the forward model closes the residual OpenCV's fixed-point iteration leaves.
    for (int i = 0; i < 8; ++i) {
      Eigen::Matrix2d J;
      const Eigen::Vector2d err = distort_normalized(cam, xn, &J) - xd;
      if (err.norm() < 1e-16) break;
      const Eigen::Vector2d step = J.partialPivLu().solve(err);
      if (!step.allFinite()) return std::nullopt;
      xn -= step;
    }
  }
  const Eigen::Vector3d los = Eigen::Vector3d(xn.x(), xn.y(), 1.0).normalized();
  if (!los.allFinite()) return std::nullopt;
  return los;
}

std::optional<Eigen::Vector2d> pixel_from_los(const CameraModel& cam, const Eigen::Vector3d& los,
                                              Eigen::Matrix<double, 2, 3>* jacobian) {
  if (!los.allFinite() || los.z() <= 1e-12 * los.norm()) return std::nullopt;
  const double iz = 1.0 / los.z();
  const Eigen::Vector2d xn(los.x() * iz, los.y() * iz);
  Eigen::Matrix2d Jd;
  const Eigen::Vector2d xd = distort_normalized(cam, xn, jacobian != nullptr ? &Jd : nullptr);
  if (jacobian != nullptr) {
    Eigen::Matrix<double, 2, 3> dxn;
    dxn << iz, 0.0, -xn.x() * iz, 0.0, iz, -xn.y() * iz;
    const Eigen::Matrix2d F = Eigen::Vector2d(cam.fx_px, cam.fy_px).asDiagonal();
    *jacobian = F * Jd * dxn;
  }
  return Eigen::Vector2d(cam.fx_px * xd.x() + cam.cx_px, cam.fy_px * xd.y() + cam.cy_px);
}

bool in_image(const CameraModel& cam, const Eigen::Vector2d& p, double margin_px) {
  return p.allFinite() && p.x() >= -0.5 + margin_px && p.y() >= -0.5 + margin_px &&
         p.x() <= cam.width_px - 0.5 - margin_px && p.y() <= cam.height_px - 0.5 - margin_px;
}

}  // namespace coopnav::vision
