name: soak_8_deputies_2h
description: "The soak: the 8-deputy formation (r = 100 m, delta-chi = 70 deg) for 2 h, IMU at 100 Hz; the test makes the deputies join and leave"
# sim/scenarios/formations/mu0_dchi70_r100_8deputies.yaml run for 2 h of simulated time with the IMU
# at 100 Hz (half the paper's rate: the soak's CPU budget), for sim_live_soak_tests (docs/soak.md).
origin: {lat_deg: 40.85, lon_deg: 14.25, height_m: 0.0}   # Naples; the paper gives no site
start: {gps_week: 1590, tow_s: 381600}                     # 2010-07-01 10:00 GPST, epoch of the ephemeris below
duration_s: 7200
rms_from_s: 60                                             # the paper's RMS/max start at t = 60 s
seed: 1
assumptions:
  - "Formation: 8 deputies at r = 100 m, mu = 0, bearings chi + (j/(N-1) - 1/2) delta-chi, j = 0..7 (slots: 8), as the two deputies of Table 2 row 3 with more between them"
  - "Chief speed 0.35 m/s on the Fig. 3 path (case 3: with the deputy at [-100, -20] m the azimuth has turned about 30 deg at 200 s), altitude 20 m; quasi-straight line = 2 m lateral sinusoid (60 s) with 1 deg pitch/roll sinusoids"
  - "GNSS: GPS only, broadcast orbits of 2010-07-01 (IGS brdc1820.10n), 1 Hz, 2 m white pseudorange noise, 10 deg mask"
  - "Cooperative measurements at 1 Hz, no latency. CDGNSS baseline error: white (0.01, 0.01, 0.02) m plus a Gauss-Markov part (0.03, 0.03, 0.05) m with tau 10 s (multipath; vertical about 1.7 x horizontal, as VDOP/HDOP); the engine reports the total as its covariance. Each baseline error drawn independently (cdgnss_chief_variance_share 0), as eq. 11 treats them"
  - "Camera LOS error: white sigma = IFOV 0.030 deg plus a Gauss-Markov part 0.030 deg with tau 10 s (centroid bias as the target's aspect changes)"
  - "Camera boresight calibration error: C_b^c known to 0.025 deg (1 sigma) per camera axis, a constant rotation drawn once per run and unknown to the filter (eq. 6 takes C_b^c as exact); it sets a floor of about 0.02 deg on each attitude angle whatever the geometry"
  - "Magnetometer heading bias 2 deg unknown to the filter, 0.5 deg noise, 10 Hz; the filter assumes 3 deg (a 1 deg assumption makes the filter so sure of the biased heading that its gate rejects every deputy)"
  - "IMU: Table 1 (HG1120 class) at 100 Hz; in-run bias as first-order Gauss-Markov, tau 600 s, sigma = stability"
  - "Measurement level: the FOV is not simulated (cases 2 and 3 assume an omnidirectional camera)"
imu:
  rate_hz: 100
  bias_correlation_time_s: 600
  grade: {velocity_random_walk_mps_per_sqrt_h: 0.04, accel_bias_stability_mg: 0.03, accel_bias_repeatability_mg: 5,
          angular_random_walk_deg_per_sqrt_h: 0.3, gyro_bias_stability_deg_per_h: 10, gyro_bias_repeatability_deg_per_h: 260}
magnetometer: {rate_hz: 10, heading_bias_deg: 2.0, sigma_deg: 0.5, filter_sigma_deg: 3.0}
gnss: {nav: "rtklib:brdc1820.10n", rate_hz: 1, pseudorange_sigma_m: 2.0, elevation_mask_deg: 10}
cooperative: {rate_hz: 1, cdgnss_chief_variance_share: 0.0, cdgnss_sigma_ned_m: [0.01, 0.01, 0.02], cdgnss_correlated_sigma_ned_m: [0.03, 0.03, 0.05],
              cdgnss_correlation_time_s: 10, camera_sigma_deg: 0.030, camera_correlated_sigma_deg: 0.030,
              camera_correlation_time_s: 10, camera_misalignment_sigma_deg: 0.025, camera_lever_arm_b_m: [0.10, 0.0, 0.05]}
vehicles:
  - id: chief
    role: chief
    path: {kind: line, speed_mps: 0.35, course_deg: 90, heading_deg: 90, altitude_m: 20, lateral_amplitude_m: 2, lateral_period_s: 60,
           pitch_amplitude_deg: 1, pitch_period_s: 50, roll_amplitude_deg: 1, roll_period_s: 35}
  - {id: deputy1, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 0, slots: 8}}
  - {id: deputy2, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 1, slots: 8}}
  - {id: deputy3, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 2, slots: 8}}
  - {id: deputy4, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 3, slots: 8}}
  - {id: deputy5, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 4, slots: 8}}
  - {id: deputy6, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 5, slots: 8}}
  - {id: deputy7, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 6, slots: 8}}
  - {id: deputy8, role: deputy, path: {kind: formation, of: chief, range_m: 100, elevation_deg: 0, centre_deg: 0, separation_deg: 70, slot: 7, slots: 8}}
