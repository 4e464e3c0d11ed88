#include "coopnav/estimator/filter_config.hpp"

namespace coopnav::estimator {

InitialSigmas InitialSigmas::from_grade(const ImuGradeSi& grade) {
  InitialSigmas s;
  s.accel_bias_mps2.setConstant(grade.accel_bias_repeatability_mps2);
  s.gyro_bias_radps.setConstant(grade.gyro_bias_repeatability_radps);
  return s;
}

}  // namespace coopnav::estimator
