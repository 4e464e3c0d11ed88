#include "coopnav/estimator/filter_config.hpp"

#include <cmath>

namespace coopnav::estimator {

InitialSigmas InitialSigmas::from_grade(const ImuGradeSi& grade) {
  InitialSigmas s;
  s.accel_bias_mps2.setConstant(grade.accel_bias_repeatability_mps2);
  s.gyro_bias_radps.setConstant(grade.gyro_bias_repeatability_radps);
  return s;
}

double gauss_markov_variance_factor(double tau_s, double dt_s) {
  if (!(tau_s > 0.0) || !(dt_s > 0.0)) return 1.0;
  const double a = std::exp(-dt_s / tau_s);
  return (1.0 + a) / (1.0 - a);
}

}  // namespace coopnav::estimator
