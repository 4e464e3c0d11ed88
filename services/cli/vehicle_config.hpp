// A real vehicle's estimator configuration (deploy/vehicles/*.yaml): what the simulation takes
// from its scenario, for a vehicle that has no scenario. IMU noise and bias model, GNSS antenna
// lever arm and pseudorange model, camera mounting, magnetic declination, and how the heading
// is found at alignment. `coopnav estimator --vehicle-config FILE` (docs/deploy.md).
#pragma once

#include <string>

#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/gnss/code_observables.hpp"
#include "coopnav/services/estimator/core.hpp"

namespace coopnav::cli {

using estimator_service::HeadingSource;

struct VehicleConfig {
  std::string vehicle;  // the id it has on the bus
  std::string source_file;
  double imu_rate_hz = 100.0;
  estimator::FilterConfig filter;    // IMU model, lever arms, pseudorange model, camera
  gnss::CodeObservableOptions code;  // constellations, C/N0 floor, two-band combination
  HeadingSource heading = HeadingSource::automatic;
  // Course over ground as heading (a vehicle that moves where it points: car, walker, plane):
  // taken once the filter's horizontal speed holds above this, with this sigma for the
  // difference between where the body points and where it goes.
  double course_min_speed_mps = 0.8;
  double course_heading_sigma_rad = 0.26;
  // The chief's camera (`coopnav vision --vehicle-config`): its calibration file (camera.calibration,
  // relative to the vehicle file; OpenCV YAML, ROS camera_info or Kalibr camchain), its id, and
  // whether camera.lever_arm_b_m / euler_321_deg were given (else the calibration's extrinsics apply).
  std::string camera_calibration;
  std::string camera_id = "cam0";
  bool camera_mounting_given = false;
};

// Throws std::runtime_error "FILE: FIELD: what was expected" (unknown fields included).
VehicleConfig load_vehicle_config(const std::string& path);

}  // namespace coopnav::cli
