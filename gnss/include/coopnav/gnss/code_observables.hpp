// Code observables for tight coupling: per satellite of a receiver epoch, one pseudorange
// with what a single receiver can remove from it (the ionosphere, by the dual-frequency
// combination or the broadcast Klobuchar model; on one GPS/QZSS band also the group delay
// TGD), and the satellite's position, velocity and clock at transmission from the broadcast
// ephemeris; satellites flagged unhealthy are refused. The troposphere and the Sagnac rotation
// are left to the filter, which has the receiver position they need.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"

namespace coopnav::gnss {

enum class IonosphereCorrection : std::uint8_t {
  ionosphere_free,  // two bands combined: first-order ionosphere removed, noise about 3x
  broadcast_model,  // one band, less the Klobuchar delay at its frequency
  none,             // one band and no broadcast model (metres of error)
};

struct CodeObservable {
  SatelliteId satellite;
  double pseudorange_m = 0.0;  // corrected as `ionosphere` says
  IonosphereCorrection ionosphere = IonosphereCorrection::none;
  double ionosphere_delay_m = 0.0;  // removed from pseudorange_m (broadcast_model), else 0
  double frequency_hz = 0.0;        // of the first band (its Doppler gives range_rate_mps)
  double cn0_dbhz = 0.0;            // of the first band
  Eigen::Vector3d r_sat_ecef_m = Eigen::Vector3d::Zero();  // at transmission, ECEF of transmission time
  Eigen::Vector3d v_sat_ecef_mps = Eigen::Vector3d::Zero();
  double sat_clock_bias_m = 0.0;  // c * dt_sat, relativity included
  double sat_clock_drift_mps = 0.0;
  double ephemeris_variance_m2 = 0.0;
  bool has_doppler = false;
  double range_rate_mps = 0.0;  // -lambda * Doppler of the first band
};

struct CodeObservableOptions {
  // One receiver clock per constellation in the filter: GPS alone by default.
  bool gps = true, galileo = false, beidou = false, qzss = false;
  double min_cn0_dbhz = 25.0;
  bool combine_two_bands = true;  // ionosphere-free when the satellite has two bands
};

// Why satellites of an epoch gave no observable (cumulative when the same struct is reused).
struct CodeObservableRejects {
  std::uint64_t constellation_not_used = 0;
  std::uint64_t no_usable_signal = 0;  // no pseudorange, an unknown band, below min_cn0_dbhz, non-finite
  std::uint64_t no_ephemeris = 0;      // none that covers the transmission time
  std::uint64_t unhealthy = 0;         // the broadcast health flag is set
  std::uint64_t total() const { return constellation_not_used + no_usable_signal + no_ephemeris + unhealthy; }
};

// r_rx_ecef_m: the receiver's approximate position (the filter's), for the Klobuchar model's
// pierce point; a zero vector skips the model (single-band observables then come as `none`).
std::vector<CodeObservable> code_observables(const ObservationEpoch& epoch, const NavigationData& nav,
                                             const Eigen::Vector3d& r_rx_ecef_m,
                                             const CodeObservableOptions& options,
                                             CodeObservableRejects& rejects);

// Carrier frequency of an RTKLIB tracking code for a constellation, 0 when unknown.
double signal_frequency_hz(Constellation system, std::uint8_t rtklib_code);

}  // namespace coopnav::gnss
