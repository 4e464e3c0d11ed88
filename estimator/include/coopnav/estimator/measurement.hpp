// A measurement linearized about the current estimate: residual (measured minus predicted),
// Jacobian H with respect to the error state, and noise covariance R (eq. 2: dy = H dx + w).
#pragma once

#include <Eigen/Core>

#include "coopnav/estimator/error_state.hpp"

namespace coopnav::estimator {

template <int Rows, int MaxRows = Rows>
struct LinearizedMeasurement {
  Eigen::Matrix<double, Rows, 1, Eigen::ColMajor, MaxRows, 1> residual;
  Eigen::Matrix<double, Rows, kErrorStateDim, Eigen::RowMajor, MaxRows, kErrorStateDim> H;
  Eigen::Matrix<double, Rows, Rows, Eigen::ColMajor, MaxRows, MaxRows> R;
};

}  // namespace coopnav::estimator
