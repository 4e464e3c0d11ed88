// Simulated raw observables for any number of receivers, from broadcast
// ephemerides (satellite orbits and clocks), deterministic for a seed.
//
// Per observation: geometric range (Sagnac-corrected) + receiver clock bias
// and drift - satellite clock + Klobuchar ionosphere and Saastamoinen
// troposphere with slowly varying residuals + orbit / satellite-clock error,
// the last three shared by every receiver (they cancel over short baselines,
// as in reality), + per-receiver thermal noise and elevation-dependent
// Gauss-Markov multipath; carrier phase with a random integer ambiguity per
// receiver, satellite and frequency; optional cycle slips; elevation mask;
// C/N0 by elevation. L1/E1, optionally L2/E5b.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"

namespace coopnav::gnss {

struct ObservableSimOptions {
  std::uint64_t seed = 1;
  bool gps = true, galileo = true;
  bool second_frequency = false;  // GPS L2 (P(Y), code W) and Galileo E5b
  double elevation_mask_deg = 10.0;
  double code_noise_zenith_m = 0.25;  // 1 sigma, grows as 1/sin(elevation)
  double phase_noise_zenith_m = 0.002;
  double multipath_code_m = 0.4;  // Gauss-Markov, at 10 deg elevation; less higher up
  double multipath_phase_m = 0.003;
  double multipath_correlation_s = 20.0;
  double atmosphere_residual_m = 0.05;  // shared residual of the iono + tropo models
  double orbit_clock_error_m = 0.3;     // shared broadcast orbit + clock error along the line of sight
  double shared_error_correlation_s = 300.0;
  double clock_drift_sps = 1.0e-8;  // receiver clock drift (s/s); bias starts at +-100 us
  // > 0: the shared errors (atmosphere residual, orbit + clock) are a function of (seed,
  // satellite, time) on a 1 s grid from this epoch, so that separate simulators with the same
  // seed (one per vehicle, in separate processes, started at any time) draw the same ones.
  // 0: one random stream drawn in call order (shared only within one simulator).
  GpsTimeNs shared_error_origin_gps_ns = 0;
};

// Broadcast ephemerides of a nominal constellation, so that a simulation needs no
// downloaded navigation file: GPS as 24 satellites in 6 planes (55 deg, orbit
// radius 26,559.7 km, planes 60 deg apart, slots 90 deg apart, 15 deg phasing
// between planes), Galileo as its Walker 24/3/1 design (56 deg, 29,600 km).
// Circular orbits, zero satellite clocks, healthy; one ephemeris every 2 h from
// t_gps_ns over `hours`, each valid for RTKLIB within +-2 h of its reference.
// Galileo records carry both I/NAV and F/NAV source bits (usable with either
// select_galileo_message()).
NavigationData make_nominal_constellation(GpsTimeNs t_gps_ns, double hours = 24.0, bool gps = true,
                                          bool galileo = true);

class ObservableSimulator {
 public:
  // nav must outlive the simulator.
  ObservableSimulator(const NavigationData& nav, const ObservableSimOptions& options);
  ~ObservableSimulator();
  ObservableSimulator(const ObservableSimulator&) = delete;
  ObservableSimulator& operator=(const ObservableSimulator&) = delete;

  // A new receiver with its own clock, noise, multipath and ambiguities.
  int add_receiver();
  // The same with the receiver's own seed (noise, multipath, ambiguities, clock), so that a
  // vehicle simulated alone in its process draws what it draws beside the others.
  int add_receiver(std::uint64_t receiver_seed);

  // Observations of receiver at true GPS time t_gps_ns, antenna at r_ecef_m moving at v_ecef_mps.
  // Calls must go forward in time per receiver. receiver_number is RTKLIB's
  // (1 rover / deputy, 2 base / chief).
  ObservationEpoch observe(int receiver, GpsTimeNs t_gps_ns, const Eigen::Vector3d& r_ecef_m,
                           const Eigen::Vector3d& v_ecef_mps, std::uint8_t receiver_number = 1);

  // The next observation of satellite by receiver jumps by `cycles` on every
  // frequency and carries the loss-of-lock flag.
  void inject_cycle_slip(int receiver, SatelliteId satellite, int cycles);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss
