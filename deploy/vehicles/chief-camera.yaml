# The chief with its camera, for `coopnav vision --vehicle chief --vehicle-config
# deploy/vehicles/chief-camera.yaml --frames images:DIR|video:FILE|camera:N` (no scenario) and the
# estimator (`--vehicle-config`, `--align sensors`). Fields and units: services/cli/vehicle_config.hpp.
vehicle: chief
description: multirotor chief, tactical-grade MEMS IMU, forward camera
imu:
  rate_hz: 200
  velocity_random_walk_mps_per_sqrt_s: 1.0e-3
  angular_random_walk_rad_per_sqrt_s: 5.0e-4
  accel_bias_stability_mps2: 5.0e-3
  gyro_bias_stability_radps: 5.0e-5
gnss:
  antenna_lever_arm_b_m: [0.0, 0.0, -0.15]
camera:
  id: cam0
  calibration: ../cameras/chief-cam0.yaml   # relative to this file
  lever_arm_b_m: [0.12, 0.0, 0.05]          # body CoM -> camera, body axes
  euler_321_deg: [0.0, 0.0, 0.0]            # yaw pitch roll of the camera's CRF from the body: forward
