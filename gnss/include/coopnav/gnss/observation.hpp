// One receiver's raw GNSS observations at one measurement epoch.
//
// Each satellite carries up to kSignalSlots signals in the slot layout RTKLIB
// uses (slot = frequency index, then extra observation codes), so that a
// conversion to and from RTKLIB's obsd_t loses nothing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "coopnav/gnss/satellite.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::gnss {

// NFREQ + NEXOBS of the RTKLIB build coopnav links (5 frequencies + 3 extra codes).
inline constexpr int kSignalSlots = 8;

struct SignalObservation {
  std::uint8_t rtklib_code = 0;       // RTKLIB CODE_* tracking code (0: slot empty), e.g. 1 = L1C
  double pseudorange_m = 0.0;         // 0: not measured
  double carrier_phase_cycles = 0.0;  // 0: not measured
  float doppler_hz = 0.0f;
  std::uint16_t cn0_millidbhz = 0;  // carrier-to-noise density in 0.001 dB-Hz
  std::uint8_t loss_of_lock = 0;    // RINEX LLI bits: 1 slip, 2 half-cycle ambiguity
  double lock_time_s = 0.0;         // continuous tracking time when the receiver reports it, else 0

  bool empty() const { return rtklib_code == 0 && pseudorange_m == 0.0 && carrier_phase_cycles == 0.0; }
  double cn0_dbhz() const { return cn0_millidbhz * 1e-3; }
};

struct SatelliteObservation {
  SatelliteId satellite;
  std::array<SignalObservation, kSignalSlots> signals{};
};

struct ObservationEpoch {
  GpsTimeNs t_gps_ns = 0;     // receiver sampling time (GPST)
  std::uint8_t receiver = 1;  // RTKLIB receiver number: 1 rover / deputy, 2 base / chief
  std::vector<SatelliteObservation> satellites;
};

// RINEX-3 observation code of an RTKLIB tracking code ("1C", "2W", ...), "" for 0.
const char* signal_code_name(std::uint8_t rtklib_code);

}  // namespace coopnav::gnss
