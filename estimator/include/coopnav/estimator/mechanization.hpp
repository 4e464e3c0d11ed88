// Strapdown INS mechanization in NED over the WGS84 ellipsoid (Farrell, Aided Navigation,
// ch. 11): Earth rate, transport rate, Coriolis and normal gravity. The sensor values given are
// already corrected for the estimated biases and held constant over the step.
#pragma once

#include <Eigen/Core>

#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

// omega_en^n: rotation of NED relative to the Earth from velocity over the ellipsoid.
Eigen::Vector3d transport_rate_ned_radps(double lat_rad, double height_m, const Eigen::Vector3d& v_ned_mps);

// Advances position, velocity and attitude by dt_s (biases and clock are left alone).
void strapdown_step(NavState& x, const Eigen::Vector3d& specific_force_b_mps2,
                    const Eigen::Vector3d& angular_rate_b_radps, double dt_s);

}  // namespace coopnav::estimator
