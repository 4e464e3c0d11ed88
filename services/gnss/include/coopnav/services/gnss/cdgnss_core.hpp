// CdgnssCore: the chief's CDGNSS service without the bus. Deputies are discovered from their
// data: a vehicle's first usable epoch creates its engine slot (gnss::CdgnssEngine, RTKLIB,
// moving base), a silence of `engine_timeout_ns` on the run clock drops it, at most
// `max_deputies` at once. The chief's own epochs come from its receiver in the same process;
// an epoch on the bus that claims the chief's id is refused, never used as base or rover.
// Phases: waiting_for_chief (no chief epoch within the timeout), waiting_for_deputies,
// solving. Every refusal is counted under a reason id (docs/gnss.md, "The gnss service").
// No DDS, no Protobuf, no threads: inputs are queued and used at the next step().
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/services/gnss/reason_counts.hpp"

namespace coopnav::gnss_service {

enum class CdgnssPhase { waiting_for_chief, waiting_for_deputies, solving };
std::string_view to_string(CdgnssPhase p);

struct CdgnssConfig {
  std::string chief;  // this vehicle's id: the bus's epochs under it are refused
  gnss::CdgnssOptions engine;
  int max_deputies = 32;
  std::int64_t engine_timeout_ns = 2'000'000'000;
  // A deputy epoch older than now minus this is refused as stale (0: no check). Off for
  // recorded sources, whose sparse epochs still pair long after their time tag.
  std::int64_t stale_after_ns = 0;
  // A deputy's epochs closer together than this (data time) are a flood: refused.
  std::int64_t min_epoch_interval_ns = 10'000'000;
};

struct NamedBaseline {
  std::string deputy;
  gnss::CdgnssBaseline baseline;  // fixed or float only
};

// A deputy slot's life, for the command's log lines and the tests.
struct DeputyEvent {
  enum class Kind { created, dropped, over_capacity };
  Kind kind = Kind::created;
  std::string deputy;
  std::int64_t t_gps_ns = 0;    // run clock at the step
  std::int64_t silent_ns = 0;   // dropped: since its last epoch
  std::uint64_t baselines = 0;  // dropped: baselines it produced
};

struct DeputySummary {
  std::string deputy;
  gnss::DeputyHealth health;
  std::uint64_t baselines = 0;
};

class CdgnssCore {
 public:
  // nav outlives the core; the command's SPP shares it, deputies' ephemerides are merged into it.
  CdgnssCore(gnss::NavigationData& nav, CdgnssConfig config);
  ~CdgnssCore();
  CdgnssCore(const CdgnssCore&) = delete;
  CdgnssCore& operator=(const CdgnssCore&) = delete;

  void add_chief_epoch(const gnss::ObservationEpoch& e);
  // Another vehicle's epoch (gnss/raw).
  void add_epoch(std::string_view vehicle, const gnss::ObservationEpoch& e);
  // A deputy's broadcast orbit; false when the navigation data cannot use it.
  bool add_ephemeris(const gnss::Ephemeris& e);
  // A deputy's ionosphere model fills in one the chief's receiver has not decoded yet; the
  // chief's own UTC parameters stay. False when nothing changed.
  bool add_ionosphere_utc(gnss::IonosphereUtc p);
  // What the adapter refused before the core (a bad message): counted under `reason`.
  void refuse(std::string_view reason, std::uint64_t n = 1);

  // Runs the engine on what was queued, creates and drops deputy slots; returns the usable
  // (fixed or float) baselines.
  std::vector<NamedBaseline> step(std::int64_t now_gps_ns);
  std::vector<DeputyEvent> take_events();

  CdgnssPhase phase() const;
  std::int64_t phase_since_gps_ns() const;
  std::vector<std::string> deputies() const;
  std::vector<DeputySummary> summaries() const;
  // The core's refusals and the engine's (live and dropped slots): cdgnss.<reason>.
  ReasonCounts rejections() const;
  std::uint64_t baselines() const;
  std::uint64_t unusable_solutions() const;  // single or no solution: not published
  std::uint64_t engines_created() const;
  std::uint64_t engines_dropped() const;
  std::uint64_t ephemerides_merged() const;
  std::uint64_t ionosphere_sets_merged() const;
  const CdgnssConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coopnav::gnss_service
