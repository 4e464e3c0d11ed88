// Multi-deputy carrier-phase differential GNSS (CDGNSS) engine.
//
// One RTKLIB rtk_t per deputy, allocated when the deputy is added and freed
// when it is removed. In moving-base mode the chief is the base and each
// deputy a rover, so each solution is the baseline r_s->d from the chief s to
// the deputy d (paper notation), resolved in the chief's local NED frame.
// Epochs are paired by GPS time tag within a tolerance, never by arrival order.
// Not thread-safe: one engine is driven by one thread.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::gnss {

using DeputyId = std::uint32_t;

enum class CdgnssMode : std::uint8_t {
  moving_base,  // chief position from SPP of its own observations every epoch (RTKLIB PMODE_MOVEB)
  kinematic,    // chief static at CdgnssOptions::base_ecef_m, deputy moving (PMODE_KINEMA)
  static_base,  // both static, deputy position estimated as a constant (PMODE_STATIC)
};

enum class AmbiguityMode : std::uint8_t { off, continuous, instantaneous, fix_and_hold };

enum class FixStatus : std::uint8_t { none, single, float_ambiguities, fixed };

const char* to_string(FixStatus status);

struct CdgnssOptions {
  CdgnssMode mode = CdgnssMode::moving_base;
  int frequencies = 2;  // 1: L1/E1 only, 2: L1+L2 (E1+E5b)
  bool gps = true, galileo = true, glonass = false, beidou = false, qzss = false;
  double elevation_mask_deg = 15.0;
  AmbiguityMode ambiguity_mode = AmbiguityMode::continuous;
  double ratio_threshold = 3.0;                           // LAMBDA ratio test to accept integer ambiguities
  Eigen::Vector3d base_ecef_m = Eigen::Vector3d::Zero();  // kinematic / static_base only

  // |t_deputy - t_chief| accepted as the same epoch: RTKLIB's DTTOL. Receivers that steer their
  // clock only to within milliseconds (GEONET 0759 / 3040 end up 6 ms apart) need more than 5 ms.
  double pairing_tolerance_s = 0.025;
  int buffered_epochs = 8;  // per stream, for the other side arriving late
  // Health: the deputy's filter restarts after this many epochs in a row
  // without solution, after a gap in its stream, or after a baseline jump.
  int reset_after_failed_epochs = 10;
  double reset_after_gap_s = 60.0;
  double reset_on_jump_m = 50.0;  // between consecutive solutions, beyond what max speed explains
  double max_relative_speed_mps = 100.0;
};

struct CdgnssBaseline {
  DeputyId deputy = 0;
  GpsTimeNs t_gps_ns = 0;  // measurement time: deputy time tag minus its receiver clock bias (GPST)
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();       // chief -> deputy, NED at the chief
  Eigen::Matrix3d cov_r_sd_ned_m2 = Eigen::Matrix3d::Zero();  // full 3x3
  Eigen::Vector3d r_sd_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_chief_ecef_m = Eigen::Vector3d::Zero();  // base position used (SPP in moving base)
  FixStatus status = FixStatus::none;
  double ratio = 0.0;
  int satellites = 0;
  double age_s = 0.0;  // t_deputy - t_chief
};

struct ConstellationCount {
  int gps = 0, glonass = 0, galileo = 0, beidou = 0, qzss = 0;
  int total() const { return gps + glonass + galileo + beidou + qzss; }
};

// What happened to one deputy, and why things were dropped.
struct DeputyHealth {
  std::uint64_t epochs_received = 0;
  std::uint64_t epochs_solved = 0;
  std::uint64_t epochs_fixed = 0;
  std::uint64_t epochs_float = 0;
  std::uint64_t epochs_failed = 0;     // paired, but RTKLIB found no solution
  std::uint64_t duplicate_epochs = 0;  // same time tag as an earlier one
  std::uint64_t backwards_epochs = 0;  // older than one already processed
  std::uint64_t unmatched_epochs = 0;  // no chief epoch within the tolerance
  std::uint64_t rejected_signals = 0;  // NaN/Inf or absurd observables removed
  std::uint64_t resets = 0;
  int consecutive_failures = 0;
  double last_ratio = 0.0;
  double last_age_s = 0.0;
  FixStatus last_status = FixStatus::none;
  ConstellationCount satellites_used;  // at the last solution
  double fix_ratio() const {
    return epochs_solved ? static_cast<double>(epochs_fixed) / static_cast<double>(epochs_solved) : 0.0;
  }
};

struct ChiefHealth {
  std::uint64_t epochs_received = 0;
  std::uint64_t duplicate_epochs = 0;
  std::uint64_t backwards_epochs = 0;
  std::uint64_t rejected_signals = 0;
};

class CdgnssEngine {
 public:
  using BaselineSink = std::function<void(const CdgnssBaseline&)>;

  // nav must outlive the engine; it may gain ephemerides between epochs.
  CdgnssEngine(const NavigationData& nav, const CdgnssOptions& options, BaselineSink sink);
  ~CdgnssEngine();
  CdgnssEngine(const CdgnssEngine&) = delete;
  CdgnssEngine& operator=(const CdgnssEngine&) = delete;

  // Returns false when the deputy exists already (add) or is unknown (remove).
  bool add_deputy(DeputyId id);
  bool remove_deputy(DeputyId id);
  bool has_deputy(DeputyId id) const;
  std::vector<DeputyId> deputies() const;

  // Feed epochs in any interleaving; baselines go to the sink as soon as both
  // sides of an epoch are present. push_deputy returns false for an unknown deputy.
  void push_chief(const ObservationEpoch& epoch);
  bool push_deputy(DeputyId id, const ObservationEpoch& epoch);

  // Restarts a deputy's filter (ambiguities and states) without reallocating it.
  bool reset_deputy(DeputyId id);

  const DeputyHealth* health(DeputyId id) const;
  const ChiefHealth& chief_health() const;
  const CdgnssOptions& options() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss
