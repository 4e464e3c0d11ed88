#include "coopnav/estimator/non_holonomic_model.hpp"

#include "coopnav/core/rotation.hpp"

namespace coopnav::estimator {

NonHolonomicMeasurement linearize_non_holonomic(const NavState& x, double sigma_lateral_mps,
                                                double sigma_vertical_mps) {
  using namespace error_index;
  const Eigen::Matrix3d C_bn = x.q_nb.toRotationMatrix().transpose();  // NED -> body
  const Eigen::Vector3d v_b = C_bn * x.v_ned_mps;
  // C_n^b(true) = C_n^b (I - [rho x]): v_b(true) = C_n^b (v + dv) + C_n^b [v x] rho.
  const Eigen::Matrix3d H_rho = C_bn * core::skew(x.v_ned_mps);
  NonHolonomicMeasurement m;
  m.residual = -v_b.tail<2>();
  m.H.setZero();
  m.H.block<2, 3>(0, kVelocity) = C_bn.bottomRows<2>();
  m.H.block<2, 3>(0, kAttitude) = H_rho.bottomRows<2>();
  m.R.setZero();
  m.R(0, 0) = sigma_lateral_mps * sigma_lateral_mps;
  m.R(1, 1) = sigma_vertical_mps * sigma_vertical_mps;
  return m;
}

}  // namespace coopnav::estimator
