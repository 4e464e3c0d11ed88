#include "coopnav/estimator/earth.hpp"

#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <numbers>

namespace coopnav::estimator::earth {

Radii radii_of_curvature(double lat_rad) {
  const double s = std::sin(lat_rad);
  const double w2 = 1.0 - kEccentricitySq * s * s;
  const double w = std::sqrt(w2);
  Radii r;
  r.transverse_m = kSemiMajorAxis_m / w;
  r.meridian_m = kSemiMajorAxis_m * (1.0 - kEccentricitySq) / (w2 * w);
  return r;
}

Eigen::Vector3d gravity_ned_mps2(double lat_rad, double height_m) {
  // Gravity() gives the normal's components in a local frame: y north, z up.
  static const GeographicLib::NormalGravity& model = GeographicLib::NormalGravity::WGS84();
  double gamma_north = 0.0, gamma_up = 0.0;
  model.Gravity(lat_rad * 180.0 / std::numbers::pi, height_m, gamma_north, gamma_up);
  return Eigen::Vector3d(gamma_north, 0.0, -gamma_up);
}

namespace {
constexpr double kGammaEquator_mps2 = 9.7803253359;    // WGS84 normal gravity at the equator
constexpr double kSomiglianaK = 0.00193185265241;       // (b gamma_p - a gamma_e) / (a gamma_e)
constexpr double kGravityM = 0.00344978650684;          // omega^2 a^2 b / GM
constexpr double kNorthPerHeight_per_s2 = -8.08e-9;     // g_north = k h sin(2 lat)
}  // namespace

Eigen::Vector3d gravity_ned_closed_form_mps2(double lat_rad, double height_m) {
  const double s = std::sin(lat_rad);
  const double s2 = s * s;
  const double gamma0 = kGammaEquator_mps2 * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kEccentricitySq * s2);
  const double a = kSemiMajorAxis_m;
  const double k1 = 2.0 / a * (1.0 + kFlattening + kGravityM - 2.0 * kFlattening * s2);
  const double down = gamma0 * (1.0 - k1 * height_m + 3.0 * height_m * height_m / (a * a));
  const double north = kNorthPerHeight_per_s2 * height_m * 2.0 * s * std::cos(lat_rad);
  return Eigen::Vector3d(north, 0.0, down);
}

GravityGradient gravity_gradient_closed_form(double lat_rad, double height_m) {
  const double s = std::sin(lat_rad);
  const double c = std::cos(lat_rad);
  const double s2 = s * s;
  const double w2 = 1.0 - kEccentricitySq * s2;
  const double w = std::sqrt(w2);
  const double gamma0 = kGammaEquator_mps2 * (1.0 + kSomiglianaK * s2) / w;
  const double dgamma0 = kGammaEquator_mps2 * (2.0 * kSomiglianaK * s * c / w +
                                               (1.0 + kSomiglianaK * s2) * kEccentricitySq * s * c / (w2 * w));
  const double a = kSemiMajorAxis_m;
  const double k1 = 2.0 / a * (1.0 + kFlattening + kGravityM - 2.0 * kFlattening * s2);
  const double dk1 = 2.0 / a * (-4.0 * kFlattening * s * c);
  const double factor = 1.0 - k1 * height_m + 3.0 * height_m * height_m / (a * a);
  GravityGradient g;
  g.d_down_d_height_per_s2 = gamma0 * (-k1 + 6.0 * height_m / (a * a));
  g.d_down_d_lat_mps2_per_rad = dgamma0 * factor - gamma0 * dk1 * height_m;
  g.d_north_d_height_per_s2 = kNorthPerHeight_per_s2 * 2.0 * s * c;
  return g;
}

Eigen::Vector3d earth_rate_ned_radps(double lat_rad) {
  return Eigen::Vector3d(kRotationRate_radps * std::cos(lat_rad), 0.0,
                         -kRotationRate_radps * std::sin(lat_rad));
}

}  // namespace coopnav::estimator::earth
