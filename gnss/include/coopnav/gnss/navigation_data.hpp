// Broadcast navigation data (ephemerides and ionosphere parameters) and the
// satellite positions and clocks computed from them.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/satellite.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::gnss {

struct SatelliteState {
  Eigen::Vector3d r_ecef_m = Eigen::Vector3d::Zero();  // antenna phase centre, ECEF at transmission
  Eigen::Vector3d v_ecef_mps = Eigen::Vector3d::Zero();
  double clock_bias_s = 0.0;  // satellite clock offset, relativity included
  double clock_drift_sps = 0.0;
  double variance_m2 = 0.0;  // ephemeris error variance (URA)
  int health = 0;            // the record's broadcast health (svh); 0: healthy
};

// The broadcast ionosphere and UTC parameters of one constellation, as RTKLIB stores them.
struct IonosphereUtc {
  Constellation constellation = Constellation::gps;
  // GPS, QZSS, BeiDou, IRNSS: Klobuchar alpha0..3, beta0..3; Galileo: NeQuick ai0..ai2 (rest 0).
  std::array<double, 8> ionosphere{};
  // A0, A1, tot, WNt, dt_LS, WN_LSF, DN, dt_LSF (RTKLIB's order).
  std::array<double, 8> utc{};
  bool has_ionosphere() const;
  bool has_utc() const;
  friend bool operator==(const IonosphereUtc&, const IonosphereUtc&) = default;
};

// The constellations with broadcast ionosphere/UTC parameters here (GPS, Galileo, QZSS,
// BeiDou, IRNSS) and how many ionosphere values each has.
std::size_t ionosphere_parameter_count(Constellation c);  // 0: none

class NavigationData {
 public:
  NavigationData();
  ~NavigationData();
  NavigationData(NavigationData&&) noexcept;
  NavigationData& operator=(NavigationData&&) noexcept;

  // Reads a RINEX navigation file (v2 or v3, any constellation RTKLIB knows).
  // Throws std::runtime_error naming the file when it cannot be read.
  static NavigationData from_rinex(const std::string& path);
  // Several files (e.g. a GPS and a Galileo file) merged into one set.
  static NavigationData from_rinex(const std::vector<std::string>& paths);

  std::size_t ephemeris_count() const;

  // Adds a broadcast ephemeris, replacing the one of the same satellite, issue
  // of data and reference time. Returns false (nothing changed) when the
  // satellite has no RTKLIB number.
  bool add(const Ephemeris& ephemeris);

  // Galileo SISA beyond the 6 m the index can express (some simulators write
  // 25 m) is read by RTKLIB as "no accuracy prediction", and such satellites
  // are then dropped. This sets those to the largest valid index (6 m).
  // Returns how many ephemerides changed.
  std::size_t clamp_galileo_accuracy();

  // Takes the broadcast ionosphere (GPS, Galileo, BeiDou) and GPS UTC parameters of
  // `other`, e.g. those a receiver decoder collected, leaving the ephemerides alone.
  void copy_ionosphere_utc(const NavigationData& other);

  // The parameters held per constellation, for those that have any (ionosphere or UTC).
  std::vector<IonosphereUtc> ionosphere_utc() const;
  // Replaces one constellation's parameters. Returns false (nothing changed) for a
  // constellation without them or a value that is not finite.
  bool set_ionosphere_utc(const IonosphereUtc& parameters);

  // Every ephemeris held, in storage order.
  std::vector<Ephemeris> ephemerides() const;

  // State of a satellite at GPS time t_tx_gps_ns (signal transmission time), from
  // the broadcast ephemeris; nullopt when no valid ephemeris covers that time.
  std::optional<SatelliteState> satellite_state(SatelliteId id, GpsTimeNs t_tx_gps_ns) const;

  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Which Galileo navigation message RTKLIB's orbit selection accepts. PROCESS-WIDE
// (RTKLIB keeps it in a global): set it once at start-up, before any engine runs.
// RTKLIB 2.4.3 b34 accepts only I/NAV by default; a file with F/NAV records only
// (data source bit 8) needs fnav or its Galileo satellites are silently unused.
enum class GalileoMessage : std::uint8_t { inav, fnav };
void select_galileo_message(GalileoMessage message);
GalileoMessage selected_galileo_message();

}  // namespace coopnav::gnss
