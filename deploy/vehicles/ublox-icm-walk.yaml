# A real vehicle: the hand-held u-blox receiver + TDK ICM-45686 IMU of the walk recording
# (../shared/data/imu_gnss/ublox_icm_walk). `coopnav estimator --vehicle walker
# --vehicle-config deploy/vehicles/ublox-icm-walk.yaml --align sensors` (docs/deploy.md).
# Fields and units: services/cli/vehicle_config.hpp.
vehicle: walker
description: hand-held walk, consumer MEMS IMU at ~152 Hz, multi-band u-blox receiver at 4 Hz
imu:
  rate_hz: 152
  # Consumer MEMS, inflated for hand-held motion that the strapdown model does not capture.
  velocity_random_walk_mps_per_sqrt_s: 2.0e-3
  angular_random_walk_rad_per_sqrt_s: 1.0e-3
  accel_bias_stability_mps2: 0.01
  accel_bias_repeatability_mps2: 0.05
  gyro_bias_stability_radps: 1.0e-4
  gyro_bias_repeatability_radps: 2.0e-3
  bias_correlation_time_s: 300
  bias_estimates_decay: true    # no turn-on figure: the whole bias is Gauss-Markov
gnss:
  antenna_lever_arm_b_m: [0.0, -0.05, 0.0]   # IMU -> antenna, body axes (the recording's README)
  elevation_mask_deg: 10
  # Ionosphere-free code is about 3x noisier than one band; walking multipath adds 1-2 m.
  pseudorange_sigma_zenith_m: 1.5
  pseudorange_sigma_elevation_m: 1.0
  constellations: [gps]          # one receiver clock in the filter
  min_cn0_dbhz: 25
  combine_two_bands: true
  troposphere_model: true
magnetometer:
  use: false                     # the recording has none
alignment:
  heading: course                # a walker goes where the device points
  course_min_speed_mps: 0.8
  course_heading_sigma_deg: 15
