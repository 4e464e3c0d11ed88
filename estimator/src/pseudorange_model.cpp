#include "coopnav/estimator/pseudorange_model.hpp"

#include <algorithm>
#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/rotation.hpp"
#include "coopnav/estimator/geodesy.hpp"

namespace coopnav::estimator {

namespace {
constexpr double kOmegaOverC = core::earth::kRotationRate_radps / core::earth::kSpeedOfLight_mps;

// Saastamoinen zenith delay (hydrostatic + wet) with a standard atmosphere; 0 outside -100 m..10 km.
double troposphere_zenith_delay_m(double lat_rad, double height_m) {
  if (height_m < -100.0 || height_m > 1e4) return 0.0;
  const double hgt = std::max(height_m, 0.0);
  constexpr double kRelativeHumidity = 0.7;
  const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * hgt, 5.2568);
  const double temp_k = 15.0 - 6.5e-3 * hgt + 273.16;
  const double e_hpa = 6.108 * kRelativeHumidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  const double hydro =
      0.0022768 * pressure_hpa / (1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028 * hgt / 1e3);
  const double wet = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa;
  return hydro + wet;
}
}  // namespace

double troposphere_delay_m(double lat_rad, double height_m, double elevation_rad) {
  if (elevation_rad <= 0.0) return 0.0;
  return troposphere_zenith_delay_m(lat_rad, height_m) / std::sin(elevation_rad);  // cos(zenith angle)
}

int linearize_pseudoranges(const NavState& x, std::span<const PseudorangeObs> obs, const FilterConfig& config,
                           PseudorangeMeasurement& out, std::span<PseudorangeRowInfo> info) {
  using namespace error_index;
  const Eigen::Matrix3d C_en = core::C_en(x.lat_rad, x.lon_rad);
  const Eigen::Matrix3d J_geo = geodesy::ecef_jacobian_wrt_geodetic(x.lat_rad, x.lon_rad, x.height_m);
  const Eigen::Vector3d lever_n = x.q_nb * config.r_antenna_b_m;
  const Eigen::Vector3d r_rx = core::ecef_from_geodetic(x.lat_rad, x.lon_rad, x.height_m) + C_en * lever_n;
  const Eigen::Vector3d v_rx = C_en * x.v_ned_mps;
  const Eigen::Matrix3d C_en_skew_lever = C_en * core::skew(lever_n);
  // d(C_en v_ned) / d[lat, lon, h]: with C_en = [n e d], dn/dlat = d, dd/dlat = -n.
  Eigen::Matrix3d dv_rx_d_geo = Eigen::Matrix3d::Zero();
  {
    const double sl = std::sin(x.lat_rad), cl = std::cos(x.lat_rad), so = std::sin(x.lon_rad),
                 co = std::cos(x.lon_rad);
    const Eigen::Vector3d& v = x.v_ned_mps;
    dv_rx_d_geo.col(0) = v.x() * C_en.col(2) - v.z() * C_en.col(0);
    dv_rx_d_geo.col(1) = v.x() * Eigen::Vector3d(sl * so, -sl * co, 0.0) +
                         v.y() * Eigen::Vector3d(-co, -so, 0.0) +
                         v.z() * Eigen::Vector3d(cl * so, -cl * co, 0.0);
  }

  // Per epoch, not per satellite: the zenith troposphere and the mask's sine.
  const double tropo_zenith_m =
      config.apply_troposphere_model ? troposphere_zenith_delay_m(x.lat_rad, x.height_m) : 0.0;
  const double sin_mask = std::sin(config.elevation_mask_rad);
  const double sigma_zenith_sq = config.pseudorange_sigma_zenith_m * config.pseudorange_sigma_zenith_m;

  int rows = 0;
  int doppler_rows = 0;
  for (const PseudorangeObs& o : obs) doppler_rows += o.has_doppler ? 1 : 0;
  const int max_rows = std::min<int>(kMaxPseudorangeRows, static_cast<int>(info.size()));
  const int capacity = std::min<int>(max_rows, static_cast<int>(obs.size()) + doppler_rows);
  out.residual.resize(capacity);
  out.H.setZero(capacity, kErrorStateDim);
  out.R.setZero(capacity, capacity);

  for (int i = 0; i < static_cast<int>(obs.size()) && rows < capacity; ++i) {
    const PseudorangeObs& o = obs[i];
    const Eigen::Vector3d d = o.r_sat_ecef_m - r_rx;
    const double geometric = d.norm();
    if (!(geometric > 1.0)) continue;
    const Eigen::Vector3d u = d / geometric;    // receiver -> satellite, ECEF
    const double sin_el = -C_en.col(2).dot(u);  // -(u in NED).down
    if (sin_el < sin_mask || sin_el <= 0.0) continue;
    const double el = std::asin(std::min(sin_el, 1.0));

    const double sagnac = kOmegaOverC * (o.r_sat_ecef_m.x() * r_rx.y() - o.r_sat_ecef_m.y() * r_rx.x());
    const double tropo = tropo_zenith_m / sin_el;
    const double predicted =
        geometric + sagnac + x.clock_bias_m - o.sat_clock_bias_m + o.iono_delay_m + tropo;
    // d range / d r_rx = -u^T plus the Sagnac term's gradient.
    const Eigen::RowVector3d d_range_d_rrx =
        -u.transpose() + kOmegaOverC * Eigen::RowVector3d(-o.r_sat_ecef_m.y(), o.r_sat_ecef_m.x(), 0.0);
    out.residual(rows) = o.pseudorange_m - predicted;
    out.H.block<1, 3>(rows, kPosition) = d_range_d_rrx * J_geo;
    // Antenna at r + C_en (I + [rho x]) C_b^n l: d r_rx / d rho = -C_en [(C_b^n l) x].
    out.H.block<1, 3>(rows, kAttitude) = -d_range_d_rrx * C_en_skew_lever;
    out.H(rows, kClockBias) = 1.0;
    double sigma = o.sigma_m;
    if (!(sigma > 0.0)) {
      const double b = config.pseudorange_sigma_elevation_m / sin_el;
      sigma = std::sqrt(sigma_zenith_sq + b * b);
    }
    out.R(rows, rows) = sigma * sigma;
    info[rows] = {i, false, el};
    ++rows;

    if (o.has_doppler && rows < capacity) {
      const Eigen::Vector3d dv = o.v_sat_ecef_mps - v_rx;
      const double sagnac_rate =
          kOmegaOverC * (o.v_sat_ecef_mps.x() * r_rx.y() + o.r_sat_ecef_m.x() * v_rx.y() -
                         o.v_sat_ecef_mps.y() * r_rx.x() - o.r_sat_ecef_m.y() * v_rx.x());
      const double predicted_rate = u.dot(dv) + sagnac_rate + x.clock_drift_mps - o.sat_clock_drift_mps;
      out.residual(rows) = o.range_rate_mps - predicted_rate;
      // d(u . dv)/d r_rx = -dv^T (I - u u^T) / range, plus the Sagnac rate's gradients; the
      // receiver's ECEF velocity C_en v_ned also turns with latitude and longitude.
      const Eigen::RowVector3d d_rate_d_rrx =
          -(dv.transpose() - dv.dot(u) * u.transpose()) / geometric +
          kOmegaOverC * Eigen::RowVector3d(-o.v_sat_ecef_mps.y(), o.v_sat_ecef_mps.x(), 0.0);
      const Eigen::RowVector3d d_rate_d_vrx =
          -u.transpose() + kOmegaOverC * Eigen::RowVector3d(-o.r_sat_ecef_m.y(), o.r_sat_ecef_m.x(), 0.0);
      out.H.block<1, 3>(rows, kPosition) = d_rate_d_rrx * J_geo + d_rate_d_vrx * dv_rx_d_geo;
      out.H.block<1, 3>(rows, kVelocity) = d_rate_d_vrx * C_en;
      out.H(rows, kClockDrift) = 1.0;
      out.R(rows, rows) = o.range_rate_sigma_mps * o.range_rate_sigma_mps;
      info[rows] = {i, true, el};
      ++rows;
    }
  }
  out.residual.conservativeResize(rows);
  out.H.conservativeResize(rows, kErrorStateDim);
  out.R.conservativeResize(rows, rows);
  return rows;
}

}  // namespace coopnav::estimator
