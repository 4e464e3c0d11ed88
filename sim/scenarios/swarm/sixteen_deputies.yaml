name: swarm_sixteen_deputies
description: "16 deputies 100 m from the chief, every 22 deg of bearing, on the paper's Fig. 3 chief path: the load case of the live swarm"
# The mu0_dchi70_r100 case with more deputies and a shorter run (tests and benchmarks of the live swarm).
# Every assumption the paper leaves open is written here (see docs/results.md).
origin: {lat_deg: 40.85, lon_deg: 14.25, height_m: 0.0}   # Naples; the paper gives no site
start: {gps_week: 1590, tow_s: 381600}                     # 2010-07-01 10:00 GPST, epoch of the ephemeris below
duration_s: 120
rms_from_s: 40
seed: 1
assumptions:
  - "Chief speed 5 m/s, altitude 20 m; quasi-straight line = 2 m lateral sinusoid (60 s) with 1 deg pitch/roll sinusoids"
  - "GNSS: GPS only, broadcast orbits of 2010-07-01 (IGS brdc1820.10n), 1 Hz, 2 m white pseudorange noise, 10 deg mask"
  - "Cooperative measurements at 1 Hz, no latency. CDGNSS baseline error: white (0.01, 0.01, 0.02) m plus a Gauss-Markov part (0.03, 0.03, 0.10) m with tau 10 s (multipath); the engine reports the total as its covariance"
  - "Camera LOS error: white sigma = IFOV 0.030 deg plus a Gauss-Markov part 0.030 deg with tau 10 s (centroid bias as the target's aspect changes)"
  - "Magnetometer heading bias 2 deg unknown to the filter, 0.5 deg noise, 10 Hz; the filter assumes 3 deg (a 1 deg assumption makes the filter so sure of the biased heading that its gate rejects every deputy)"
  - "IMU: Table 1 (HG1120 class) at 200 Hz; in-run bias as first-order Gauss-Markov, tau 600 s, sigma = stability"
  - "Measurement level: the FOV is not simulated (cases 2 and 3 assume an omnidirectional camera)"
imu:
  rate_hz: 200
  bias_correlation_time_s: 600
  grade: {velocity_random_walk_mps_per_sqrt_h: 0.04, accel_bias_stability_mg: 0.03, accel_bias_repeatability_mg: 5,
          angular_random_walk_deg_per_sqrt_h: 0.3, gyro_bias_stability_deg_per_h: 10, gyro_bias_repeatability_deg_per_h: 260}
magnetometer: {rate_hz: 10, heading_bias_deg: 2.0, sigma_deg: 0.5, filter_sigma_deg: 3.0}
gnss: {nav: "rtklib:brdc1820.10n", rate_hz: 1, pseudorange_sigma_m: 2.0, elevation_mask_deg: 10}
cooperative: {rate_hz: 1, cdgnss_sigma_ned_m: [0.01, 0.01, 0.02], cdgnss_correlated_sigma_ned_m: [0.03, 0.03, 0.10],
              cdgnss_correlation_time_s: 10, camera_sigma_deg: 0.030, camera_correlated_sigma_deg: 0.030,
              camera_correlation_time_s: 10, camera_lever_arm_b_m: [0.10, 0.0, 0.05]}
vehicles:
  - id: chief
    role: chief
    path: {kind: line, speed_mps: 5, course_deg: 90, heading_deg: 90, altitude_m: 20, lateral_amplitude_m: 2, lateral_period_s: 60,
           pitch_amplitude_deg: 1, pitch_period_s: 50, roll_amplitude_deg: 1, roll_period_s: 35}
  - {id: deputy1, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: -180, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy2, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: -157.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy3, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: -135, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy4, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: -112.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy5, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: -90, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy6, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: -67.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy7, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: -45, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy8, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: -22.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy9, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy10, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: 22.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy11, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 45, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy12, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: 67.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy13, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 90, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy14, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: 112.5, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy15, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 135, separation_deg: 0, slot: 0, slots: 1}}
  - {id: deputy16, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 10, centre_deg: 157.5, separation_deg: 0, slot: 0, slots: 1}}
