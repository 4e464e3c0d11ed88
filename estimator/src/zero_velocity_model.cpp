#include "coopnav/estimator/zero_velocity_model.hpp"

namespace coopnav::estimator {

ZeroVelocityMeasurement linearize_zero_velocity(const NavState& x, double sigma_mps) {
  ZeroVelocityMeasurement m;
  m.residual = -x.v_ned_mps;
  m.H.setZero();
  m.H.block<3, 3>(0, error_index::kVelocity).setIdentity();
  m.R = Eigen::Matrix3d::Identity() * sigma_mps * sigma_mps;
  return m;
}

}  // namespace coopnav::estimator
