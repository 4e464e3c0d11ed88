#include "coopnav/estimator/non_holonomic_model.hpp"

namespace coopnav::estimator {

NonHolonomicMeasurement linearize_non_holonomic(const NavState& x, double sigma_lateral_mps,
                                                double sigma_vertical_mps) {
  using namespace error_index;
  const Eigen::Matrix3d C_nb = x.q_nb.toRotationMatrix().transpose();
  const Eigen::Vector3d v_b = C_nb * x.v_ned_mps;
  // C_n^b(true) = C_n^b (I - [rho x]): v_b(true) = C_n^b (v + dv) + C_n^b [v x] rho.
  Eigen::Matrix3d v_skew;
  const Eigen::Vector3d& v = x.v_ned_mps;
  v_skew << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  const Eigen::Matrix3d H_rho = C_nb * v_skew;
  NonHolonomicMeasurement m;
  m.residual = -v_b.tail<2>();
  m.H.setZero();
  m.H.block<2, 3>(0, kVelocity) = C_nb.bottomRows<2>();
  m.H.block<2, 3>(0, kAttitude) = H_rho.bottomRows<2>();
  m.R.setZero();
  m.R(0, 0) = sigma_lateral_mps * sigma_lateral_mps;
  m.R(1, 1) = sigma_vertical_mps * sigma_vertical_mps;
  return m;
}

}  // namespace coopnav::estimator
