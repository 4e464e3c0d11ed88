// EstimatorCore: the chief's estimator service without the bus. Typed inputs in (IMU, magnetometer,
// GNSS fix and raw epochs, ephemerides, the halves of each deputy's cooperative measurement), nav
// outputs out, at the service's rate. It pairs a deputy's cdgnss/baseline and vision/los on their
// epoch into the cooperative measurement (eqs. 8-11), forms pseudoranges, and runs its start-up as
// a named state machine:
//
//   waiting_for_imu --imu--> levelling --quasi-static window + fix--> aligning --heading--> navigating
//        ^                      (sensors)                           (coarse nav out)          |
//        |                                                                                     | IMU gap
//        beyond
//        +-------------------------------- stalled <-------------------------------------------+
//        max_imu_interval
//
// With an initial state given (a simulation's perturbed truth) the core goes from waiting_for_imu
// to navigating at the first IMU sample. Every input it refuses is counted under a stable reason
// id ("estimator.stale_imu", "estimator.cooperative.gate_rejected", ...).
// No DDS, no Protobuf, no simulator: services/estimator/node.hpp binds it to the bus.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "coopnav/estimator/cooperative_filter.hpp"
#include "coopnav/estimator/filter_config.hpp"
#include "coopnav/estimator/imu_sample.hpp"
#include "coopnav/estimator/nav_state.hpp"
#include "coopnav/gnss/code_observables.hpp"
#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/services/reason_counts.hpp"

namespace coopnav::estimator_service {

enum class Phase { waiting_for_imu, levelling, aligning, navigating, stalled };
std::string_view to_string(Phase p);

// Where the alignment takes its heading from, in this order for `automatic`.
enum class HeadingSource { automatic, cooperative, magnetometer, course };
const char* to_string(HeadingSource h);

// How raw GNSS epochs become the filter's pseudoranges.
enum class PseudorangeSource {
  simulated,         // the simulator's measurement-level epochs: first GPS signal, its own sigma,
                     // orbits from CoreConfig::navigation (the scenario's), no atmosphere
  code_observables,  // a receiver's: gnss::code_observables on orbits from gnss/ephemeris
};

struct AlignmentOptions {
  double window_s = 10.0;
  double timeout_s = 300.0;  // of run-clock time without an alignment; 0 waits for ever
  double max_force_error_mps2 = 0.3;
  double max_spread_mps2 = 0.3;
  double max_rate_deg_s = 2.0;
  double mag_bias_sigma_deg = 3.0;
  double speed_sigma_mps = 1.0;
  double coop_wait_s = 20.0;
};

// The time-correlated (Gauss-Markov) part of the cooperative errors, a property of the camera and
// of the CDGNSS engine rather than of one message: it goes into each cooperative measurement, used
// only with FilterConfig::inflate_correlated_cooperative_errors (zero: all white).
struct CorrelatedCooperativeErrors {
  Eigen::Matrix2d cov_azel_rad2 = Eigen::Matrix2d::Zero();
  double camera_correlation_time_s = 0.0;
  Eigen::Matrix3d cov_r_sd_ned_m2 = Eigen::Matrix3d::Zero();
  double cdgnss_correlation_time_s = 0.0;
};

struct CoreConfig {
  std::string vehicle;  // this vehicle's id: inputs of another vehicle are refused
  estimator::FilterConfig filter;
  double rate_hz = 2.0;          // nav output rate, of sample time
  double deputy_window_s = 1.0;  // a deputy counts as used when fused within this (+ one interval)
  AlignmentOptions align;
  HeadingSource heading = HeadingSource::automatic;
  bool course_allowed = false;  // a real vehicle's file allows the course over ground
  double course_min_speed_mps = 0.8;
  double course_heading_sigma_rad = 0.26;
  PseudorangeSource pseudoranges = PseudorangeSource::code_observables;
  gnss::CodeObservableOptions code;
  std::shared_ptr<const gnss::NavigationData> navigation;  // simulated: the scenario's orbits
  // An initial state from outside instead of the sensor alignment (a simulation: the truth
  // perturbed by one draw of the initial covariance). Called with the first IMU stamp after
  // start or a stall; nullopt waits for the next sample.
  std::function<std::optional<std::pair<estimator::NavState, estimator::InitialSigmas>>(
      std::int64_t t_gps_ns)>
      initial_state;
  // A cooperative half waits this long (of IMU time) for its partner, then is counted unpaired.
  std::int64_t pairing_horizon_ns = 3'000'000'000;
  CorrelatedCooperativeErrors correlated_cooperative;
  bool record_fused_cooperative = false;  // take_fused_cooperative() (the latency benchmark's trace)
  std::int64_t t0_gps_ns = 0;  // times in events count from here (a scenario's start); 0: the first IMU
                               // sample
};

// ---------------------------------------------------------------- inputs

struct MagInput {
  std::int64_t t_gps_ns = 0;
  bool has_heading = false;  // a compass heading, else a field vector
  double heading_rad = 0.0, heading_sigma_rad = 0.0;
  Eigen::Vector3d field_b_nt = Eigen::Vector3d::Zero();
  double field_sigma_nt = 0.0;  // mean 1-sigma per axis, 0 when not stated
};

struct FixInput {
  std::int64_t t_gps_ns = 0;
  bool has_solution = true;  // false: the receiver had none (status none)
  std::string solver;
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;
  std::optional<Eigen::Vector3d> position_sigma_ned_m;
  std::optional<Eigen::Vector3d> v_ned_mps;
  std::optional<Eigen::Vector3d> velocity_sigma_ned_mps;
  std::optional<double> gps_clock_bias_m, gps_clock_bias_sigma_m;
  double clock_drift_mps = 0.0;
};

// One GPS pseudorange of the simulator's measurement-level epoch.
struct SimulatedPseudorange {
  int prn = 0;
  double pseudorange_m = 0.0;
  double sigma_m = 0.0;
};
struct SimulatedEpoch {
  std::int64_t t_gps_ns = 0;
  std::vector<SimulatedPseudorange> satellites;
  std::uint64_t unusable = 0;  // satellites of the message that were not GPS or had no signal
};

struct BaselineInput {  // cdgnss/baseline: chief -> deputy, at the deputy's epoch
  std::string deputy;
  std::int64_t t_gps_ns = 0;
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_r_sd_ned_m2 = Eigen::Matrix3d::Zero();
};

struct LosInput {  // vision/los: camera azimuth/elevation of the deputy, eq. (9)
  std::string deputy;
  std::int64_t t_gps_ns = 0;
  double az_rad = 0.0, el_rad = 0.0;
  Eigen::Matrix2d cov_azel_rad2 = Eigen::Matrix2d::Zero();
};

// ---------------------------------------------------------------- outputs

struct NavOutput {
  std::int64_t t_gps_ns = 0;
  bool aligning = false;  // coarse: the heading is not known yet (the camera may search with it)
  estimator::NavState x;
  Eigen::VectorXd error_variances;  // diagonal of P, error_state.hpp order
  std::vector<std::string> deputies_used;
};

using ReasonCounts = services::ReasonCounts;  // counts by reason id, in the order of first use

class EstimatorCore {
 public:
  explicit EstimatorCore(CoreConfig config);
  ~EstimatorCore();
  EstimatorCore(const EstimatorCore&) = delete;
  EstimatorCore& operator=(const EstimatorCore&) = delete;

  // Inputs, of any vehicle (another vehicle's is refused as estimator.wrong_vehicle; gnss/raw
  // and gnss/fix of other vehicles are normal swarm traffic and only skipped). They are queued
  // and used at the next step().
  void add_imu(std::string_view vehicle, const estimator::ImuSample& s);
  void add_mag(std::string_view vehicle, const MagInput& m);
  void add_fix(std::string_view vehicle, const FixInput& f);
  void add_gnss_epoch(std::string_view vehicle, const gnss::ObservationEpoch& e);  // code_observables
  void add_simulated_epoch(std::string_view vehicle, const SimulatedEpoch& e);     // simulated
  void add_baseline(std::string_view chief, const BaselineInput& b);
  void add_los(std::string_view chief, const LosInput& l);
  // Orbits and broadcast ionosphere (gnss/ephemeris, any vehicle's). False when refused.
  bool add_ephemeris(const gnss::Ephemeris& e);
  bool add_ionosphere(const gnss::IonosphereUtc& p);
  // Counted under `reason` (e.g. an input the adapter could not decode: estimator.bad_raw_epoch).
  void refuse(std::string_view reason, std::uint64_t n = 1);

  // Runs everything queued: alignment, propagation, updates. `now_gps_ns` is the run clock (the
  // alignment's time-out and its cooperative wait count on it). Returns the nav outputs due.
  std::vector<NavOutput> step(std::int64_t now_gps_ns);

  Phase phase() const;
  bool aligned() const;  // the filter runs (navigating, or aligning with the heading from the course)
  std::int64_t phase_since_gps_ns() const;
  // True once the alignment from sensors has waited longer than AlignmentOptions::timeout_s.
  bool alignment_timed_out() const;
  // Why the alignment waits (empty when not waiting).
  const std::string& waiting_for() const;
  // What happened that an operator wants to read (aligned, waiting, an IMU gap, the course
  // heading), oldest first, each once; the adapter logs them.
  std::vector<std::string> take_events();
  // (deputy, epoch stamp) of each cooperative measurement fused since the last call, when
  // CoreConfig::record_fused_cooperative.
  std::vector<std::pair<std::string, std::int64_t>> take_fused_cooperative();

  const CoreConfig& config() const;
  const estimator::CooperativeFilter& filter() const;
  const ReasonCounts& rejections() const;  // the core's own (the filter's are in filter())
  std::uint64_t realignments() const;
  std::int64_t first_imu_gps_ns() const;  // 0 before the first sample
  std::uint64_t ephemerides() const;
  std::uint64_t ionosphere_sets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reason ids of the filter's rejections: "estimator.<source>.<reason>", e.g.
// "estimator.cooperative.gate_rejected".
std::string filter_reason_id(estimator::Source s, estimator::Reason r);

}  // namespace coopnav::estimator_service
