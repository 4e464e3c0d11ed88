// Magnetometer heading residual, the scalar row of eq. (3): couples only to the attitude error.
// The magnetometer's own bias is not a filter state (the paper's premise); declination is.
#pragma once

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/measurement.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

using MagnetometerMeasurement = LinearizedMeasurement<1>;

// heading residual = wrap(magnetic heading + declination - heading(estimate)).
MagnetometerMeasurement linearize_magnetometer_heading(const NavState& x, double magnetic_heading_rad,
                                                       double sigma_rad, const FilterConfig& config);

}  // namespace coopnav::estimator
