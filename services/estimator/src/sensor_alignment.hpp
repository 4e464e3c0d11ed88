// The alignment from the vehicle's own sensors: levelling from a quasi-static IMU window, heading
// from the cooperative fit of the window's paired epochs (else the magnetometer, else the course
// over ground once moving), position and velocity from the GNSS fix, the covariance from the
// alignment itself. Private to the estimator service (core.cpp).
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "coopnav/estimator/cooperative_model.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/imu_sample.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/services/estimator/core.hpp"

namespace coopnav::estimator_service::detail {

// What the alignment decided: the initial state and covariance, or why it still waits
// (`waiting`, with a short `category` to log only its changes).
struct SensorAlignment {
  bool ok = false;
  bool coarse = false;          // x0 and sigmas hold a magnetometer alignment while it waits for pairs
  bool course_pending = false;  // levelled, heading unknown: taken from the course once moving
  std::string category, waiting;
  estimator::NavState x0;
  estimator::InitialSigmas sigmas;
  std::vector<std::string> report;  // logged once aligned
};

struct AlignmentInputs {
  const std::deque<estimator::ImuSample>& imu;
  const std::deque<FixInput>& fixes;
  bool any_fix_seen = false;
  const std::deque<MagInput>& mags;
  const std::deque<estimator::CooperativeObs>& pairs;
  bool wait_for_cooperation = false;
};

SensorAlignment align_from_sensors(const CoreConfig& config, const AlignmentInputs& in);

}  // namespace coopnav::estimator_service::detail
