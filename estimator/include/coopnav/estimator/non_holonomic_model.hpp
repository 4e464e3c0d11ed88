// Non-holonomic constraint for ground vehicles: a car does not slide sideways nor leave the
// road, so the lateral and vertical body velocities are zero up to sigma (a pseudo-measurement,
// optional; body axes x forward, y right, z down at the IMU).
#pragma once

#include "coopnav/estimator/measurement.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

using NonHolonomicMeasurement = LinearizedMeasurement<2>;

// Residual 0 - [v_b_y, v_b_z] with v_b = C_n^b v_ned; H in velocity and attitude.
NonHolonomicMeasurement linearize_non_holonomic(const NavState& x, double sigma_lateral_mps,
                                                double sigma_vertical_mps);

}  // namespace coopnav::estimator
