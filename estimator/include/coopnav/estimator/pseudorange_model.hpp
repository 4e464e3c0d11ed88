// GNSS pseudorange (and optional Doppler) model for tight coupling, eq. (3): rows of H only in
// position (plus attitude through the antenna lever arm) and the receiver clock states.
#pragma once

#include <Eigen/Core>
#include <span>

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/measurement.hpp"
#include "coopnav/estimator/nav_state.hpp"

namespace coopnav::estimator {

inline constexpr int kMaxSatellites = 40;
inline constexpr int kMaxPseudorangeRows = 2 * kMaxSatellites;  // pseudorange + Doppler each

struct PseudorangeObs {
  int sat_id = 0;  // any stable number (e.g. RTKLIB's satellite number)
  Eigen::Vector3d r_sat_ecef_m = Eigen::Vector3d::Zero();  // at transmission time, ECEF at transmission
  double sat_clock_bias_m = 0.0;                           // c * dt_sat (relativity and group delay included)
  double pseudorange_m = 0.0;
  double sigma_m = 0.0;       // <= 0: the filter's elevation-dependent model
  double iono_delay_m = 0.0;  // model ionospheric delay to subtract (e.g. Klobuchar)
  bool has_doppler = false;
  double range_rate_mps = 0.0;  // -lambda * Doppler
  Eigen::Vector3d v_sat_ecef_mps = Eigen::Vector3d::Zero();
  double sat_clock_drift_mps = 0.0;
  double range_rate_sigma_mps = 0.1;
};

using PseudorangeMeasurement = LinearizedMeasurement<Eigen::Dynamic, kMaxPseudorangeRows>;

struct PseudorangeRowInfo {
  int obs_index = 0;  // index in the input span
  bool is_doppler = false;
  double elevation_rad = 0.0;
};

// Builds the rows for the satellites above the mask. Returns the number of rows; info[i]
// tells which observation row i came from. Sagnac rotation, troposphere per the config.
int linearize_pseudoranges(const NavState& x, std::span<const PseudorangeObs> obs, const FilterConfig& config,
                           PseudorangeMeasurement& out, std::span<PseudorangeRowInfo> info);

// Saastamoinen zenith delay with a standard atmosphere, mapped by 1 / sin(el).
double troposphere_delay_m(double lat_rad, double height_m, double elevation_rad);

}  // namespace coopnav::estimator
