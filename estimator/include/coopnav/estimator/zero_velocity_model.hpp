// Zero-velocity update (ZUPT) for static periods (the paper's Section 6 reference filter).
#pragma once

#include "coopnav/estimator/measurement.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

using ZeroVelocityMeasurement = LinearizedMeasurement<3>;

ZeroVelocityMeasurement linearize_zero_velocity(const NavState& x, double sigma_mps);

}  // namespace coopnav::estimator
