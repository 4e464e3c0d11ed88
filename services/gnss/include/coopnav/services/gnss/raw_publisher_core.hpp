// RawPublisherCore: one vehicle's GNSS receiver as the swarm sees it, without the bus. It takes
// the receiver's epochs and broadcast orbits (a real receiver's decoder, a RINEX replay or, in a
// simulation, the scenario's observables: the command's source, the same typed inputs) and
// makes what the vehicle publishes: the raw observation epochs (gnss/raw), an RTKLIB SPP fix
// per epoch (gnss/fix) and the navigation data (gnss/ephemeris, latched per satellite and
// message). The navigation data it solves with is the caller's, shared with the chief's CDGNSS.
// Refusals are counted under reason ids gnss.<reason> (docs/gnss.md, "The raw publisher").
// Phases: waiting_for_receiver (no epoch yet), publishing, receiver_silent (no epoch for the
// silence timeout, or the receiver's link down). No DDS, no Protobuf, no simulator, no threads:
// inputs are queued in order and used at the next step().
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/gnss/receiver.hpp"
#include "coopnav/gnss/spp.hpp"
#include "coopnav/services/gnss/reason_counts.hpp"

namespace coopnav::gnss_service {

enum class RawPublisherPhase { waiting_for_receiver, publishing, receiver_silent };
std::string_view to_string(RawPublisherPhase p);

struct RawPublisherConfig {
  gnss::SppOptions spp;  // constellations and mask of the SPP fix
  // No epoch for this long on the run clock (or for three of the receiver's last epoch intervals,
  // when longer): receiver_silent.
  std::int64_t silence_timeout_ns = 5'000'000'000;
};

// What an epoch is for. A receiver's epoch is both. A simulated chief publishes on gnss/raw the
// measurement-level pseudoranges its estimator fuses (publish only) and keeps its observed
// epochs in the process (solve only: SPP and its own CDGNSS).
struct EpochUse {
  bool publish = true;  // gnss/raw
  bool solve = true;    // SPP (gnss/fix), and the vehicle's own CDGNSS when it is the chief
};

// One gnss/ephemeris sample: a broadcast orbit or one constellation's ionosphere/UTC set.
struct EphemerisOut {
  enum class Kind { decoded, latched, ionosphere_utc };
  Kind kind = Kind::decoded;
  std::string key;     // the topic's subject: "G05", "E11/inav", "iono/GPS"
  std::string source;  // header.source; empty: the receiver's
  std::variant<gnss::Ephemeris, gnss::IonosphereUtc> data;
};

struct RawPublisherOutput {
  std::vector<EphemerisOut> ephemerides;    // gnss/ephemeris, before the epochs that may need them
  std::vector<gnss::ObservationEpoch> raw;  // gnss/raw
  std::vector<gnss::SppFix> fixes;          // gnss/fix
  std::vector<gnss::ObservationEpoch> own;  // the solved epochs, checked: the chief's CDGNSS base
  bool empty() const { return ephemerides.empty() && raw.empty() && fixes.empty() && own.empty(); }
};

class RawPublisherCore {
 public:
  // nav outlives the core: SPP solves with it, the receiver's orbits are added to it.
  explicit RawPublisherCore(gnss::NavigationData& nav, RawPublisherConfig config = {});
  ~RawPublisherCore();
  RawPublisherCore(const RawPublisherCore&) = delete;
  RawPublisherCore& operator=(const RawPublisherCore&) = delete;

  // A receiver epoch. Refused: no time tag (gnss.no_time_tag), not newer than the last one of
  // the same use (gnss.duplicate_epoch, gnss.time_backwards), no satellite left once signals
  // with a non-finite field are removed (gnss.empty_epoch; each such signal:
  // gnss.non_finite_signal).
  void add_epoch(const gnss::ObservationEpoch& e, EpochUse use = {});
  // A broadcast orbit the receiver decoded: into the navigation data and published; one the
  // navigation data cannot use is counted (gnss.unusable_ephemeris).
  void add_ephemeris(const gnss::Ephemeris& e);
  // Navigation data known beforehand (RINEX navigation files, an assisted start, a scenario's
  // orbits): every ephemeris and the ionosphere/UTC sets into the navigation data; nothing is
  // published.
  void add_navigation(const gnss::NavigationData& known);
  // Latched on gnss/ephemeris: of each satellite and message in `known`, the record nearest
  // t_ref (as RTKLIB selects it; for Galileo the nearest whose reference time has come), with
  // `source` as header.source.
  void publish_nearest(const gnss::NavigationData& known, gnss::GpsTimeNs t_ref, std::string source);
  // The receiver's own ionosphere/UTC parameters: copied into the navigation data, and each
  // constellation's set published when it differs from the one last published.
  void add_ionosphere_utc(const gnss::NavigationData& own);
  // A live receiver's link; while it is down the phase is receiver_silent.
  void set_receiver_connected(bool connected);
  // The receiver decoder's drop counters (totals): gnss.decode_error,
  // gnss.decoder_backwards_epoch, gnss.decoder_bad_signal, gnss.decoder_empty_epoch.
  void set_decoder_counters(const gnss::DecoderCounters& c);
  // What the caller refused before the core: counted under `reason`.
  void refuse(std::string_view reason, std::uint64_t n = 1);

  // Uses what was queued, in order, at run time `now_gps_ns`.
  RawPublisherOutput step(std::int64_t now_gps_ns);

  RawPublisherPhase phase() const;
  std::int64_t phase_since_gps_ns() const;
  // The core's refusals and the decoder's: gnss.<reason>; a run clock that went back:
  // gnss.clock_backwards.
  ReasonCounts rejections() const;
  std::uint64_t epochs_accepted() const;
  std::uint64_t spp_failed() const;  // solved epochs without an SPP solution
  std::uint64_t unusable_ephemerides() const;
  const RawPublisherConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss_service
