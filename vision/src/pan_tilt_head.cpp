#include "coopnav/vision/pan_tilt_head.hpp"

#include <Eigen/Geometry>

#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/units.hpp"

namespace coopnav::vision {

Eigen::Matrix3d head_rotation(const Eigen::Vector3d& u_crf) {
  const Eigen::Vector3d b = u_crf.normalized();
  Eigen::Vector3d r = Eigen::Vector3d::UnitZ().cross(b);
  r = r.norm() < 1e-6 ? Eigen::Vector3d::UnitY() : r.normalized();
  Eigen::Matrix3d R;
  R.col(0) = b;
  R.col(1) = r;
  R.col(2) = b.cross(r);
  return R;
}

ChiefAzEl azel_in_chief_crf(const Eigen::Matrix3d& C_crf_head, const AzEl& head,
                            const Eigen::Matrix2d& cov_head_rad2) {
  const auto chief_azel = [&](const Eigen::Vector2d& ae) {
    return core::azimuth_elevation_rad(C_crf_head * core::unit_from_azimuth_elevation(ae));
  };
  const Eigen::Vector2d ae_head(head.az_rad, head.el_rad);
  Eigen::Matrix2d J;
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d dk = Eigen::Vector2d::Unit(k) * h;
    Eigen::Vector2d diff = chief_azel(ae_head + dk) - chief_azel(ae_head - dk);
    diff.x() = core::wrap_pi(diff.x());
    J.col(k) = diff / (2 * h);
  }
  ChiefAzEl out;
  out.azel_rad = chief_azel(ae_head);
  out.cov_rad2 = J * cov_head_rad2 * J.transpose();
  return out;
}

}  // namespace coopnav::vision
