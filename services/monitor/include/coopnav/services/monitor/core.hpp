// MonitorCore: the ground station's view of a domain without the bus. Typed samples in (fixes,
// baselines, lines of sight, nav states, truth, service status, peers joining and leaving), a
// per-vehicle view and reports (nav, peer, service and phase changes) out.
//
// A service is identified by (vehicle, service name). It is alive while one of its evidences is:
//   - its vehicle/status (subject = the service name), its heartbeat: from a status sample until
//     the service says it is stopping, the vehicle's last status writer goes, or no status came
//     for CoreConfig::heartbeat_periods of the period the status names (status_timeout_ns when
//     it names none);
//   - a data stream it owns (gnss/fix and cdgnss/baseline: gnss, vision/los: vision, nav/state:
//     estimator, sim/truth: sensors): from a sample until that stream's peer leaves.
// A writer gone or lost on one of its data streams ends the service at once (its process is
// gone); a data timeout ends only that stream. The service leaves with the reason of its last
// evidence and joins again at its next sample.
//
// Every sample is checked before it changes the view: names too long or with control
// characters, non-finite numbers, stale (older than stale_after_ns), out of order or duplicated
// (per vehicle, stream and subject), more than max_samples_per_s from one vehicle on one stream
// (a flood), more vehicles / services / deputies than the bounds. Each refusal is counted per
// vehicle under a stable reason id ("monitor.non_finite", "monitor.flood", ...).
// No DDS, no Protobuf: services/monitor/node.hpp binds it to the bus. Not thread-safe: the node
// serialises the calls.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "coopnav/services/reason_counts.hpp"

namespace coopnav::monitor_service {

// The streams the monitor hears.
enum class Stream { fix, baseline, los, nav, truth, status };
std::string_view to_string(Stream s);
// The service that publishes a data stream ("" for status: its subject names the service).
std::string_view owner_of(Stream s);

enum class FixStatus { none, single, dgps, float_solution, fixed };
std::string_view to_string(FixStatus s);

enum class ServiceState { unspecified, starting, running, degraded, stopping };
std::string_view to_string(ServiceState s);

enum class Role { unspecified, chief, deputy, ground };

// Why a peer or a service left (none: joined).
enum class LeaveReason { none, writer_gone, liveliness_lost, data_timeout, status_timeout, stopping };
std::string_view to_string(LeaveReason r);

using ReasonCounts = services::ReasonCounts;  // counts by reason id, in the order of first use

struct CoreConfig {
  std::int64_t t0_gps_ns = 0;                      // report times count from here; 0: the first step()
  bool score_against_truth = false;                // errors of nav/state against sim/truth (simulation)
  std::int64_t status_timeout_ns = 5'000'000'000;  // 0: a status never times out
  // A service that names its heartbeat period leaves after this many periods without a status
  // (but never sooner than min_heartbeat_timeout_ns); one that names none after status_timeout_ns.
  double heartbeat_periods = 2.0;
  std::int64_t min_heartbeat_timeout_ns = 1'000'000'000;
  std::int64_t late_after_ns = 2'000'000'000;    // older on arrival: used, counted late
  std::int64_t stale_after_ns = 30'000'000'000;  // older on arrival: refused (not status)
  std::uint32_t max_samples_per_s = 500;         // per (vehicle, stream), of sample-clock time
  std::size_t max_vehicles = 64;
  std::size_t max_services_per_vehicle = 16;
  std::size_t max_deputies = 32;                // baselines and LOS tracked per chief
  std::size_t max_name_length = 64;             // vehicle, subject, deputy and service names
  std::int64_t truth_pairing_ns = 500'000'000;  // nav/state scored against truth this close
};

// ---------------------------------------------------------------- inputs

// The envelope of a sample: who sent it, under which subject, its sequence and stamp, and the
// bus clock when it arrived (late, stale and flood are judged on it).
struct SampleInfo {
  std::string_view vehicle;
  std::string_view subject;
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::int64_t received_ns = 0;
};

struct FixInput {
  FixStatus status = FixStatus::none;
};

struct NavInput {
  std::int64_t t_gps_ns = 0;
  std::vector<std::string> deputies_used;
  std::vector<double> error_variances;  // covariance diagonal, error-state order (rho at 6..8, biases 9..14)
  double heading_rad = 0.0;
  std::array<double, 3> accel_bias_b_mps2{};
  std::array<double, 3> gyro_bias_b_radps{};
  std::uint64_t imu_samples = 0;
  std::vector<std::pair<std::string, std::uint64_t>> fused;      // per deputy
  std::vector<std::pair<std::string, std::uint64_t>> not_fused;  // "bus/<reason>", "input/<reason>"
};

struct TruthInput {
  std::int64_t t_gps_ns = 0;
  double heading_rad = 0.0;
  std::array<double, 3> accel_bias_b_mps2{};
  std::array<double, 3> gyro_bias_b_radps{};
};

struct StatusInput {
  std::string service;  // the message's field; the subject is used when empty
  ServiceState state = ServiceState::unspecified;
  Role role = Role::unspecified;
  std::string phase;
  std::int64_t phase_since_gps_ns = 0;
  std::vector<std::pair<std::string, std::uint64_t>> rejections;  // by reason id, since the service started
  std::int64_t heartbeat_period_ns = 0;                           // 0: not given
};

struct PeerInput {
  std::string vehicle;
  Stream stream = Stream::fix;
  std::string topic;  // the bus's topic name, as reported
  bool joined = true;
  LeaveReason reason = LeaveReason::none;
  std::int64_t t_gps_ns = 0;
};

// ---------------------------------------------------------------- outputs

struct NavReport {
  std::string vehicle;
  std::int64_t t_gps_ns = 0;
  std::vector<std::string> deputies_used;
  std::optional<std::array<double, 3>> att_sigma_deg;  // n, e, d tilt; absent when the covariance is short
  std::optional<double> acc_bias_sigma_mps2, gyro_bias_sigma_radps;
  std::optional<double> heading_err_deg, acc_bias_err_mps2, gyro_bias_err_radps;  // against truth
  std::uint64_t imu_samples = 0;
  std::vector<std::pair<std::string, std::uint64_t>> fused, not_fused;
  bool late = false;
};

// A vehicle joining or leaving gnss/fix or nav/state (the vehicle-level peers of earlier monitors).
struct PeerReport {
  std::string vehicle, topic;
  bool joined = true;
  LeaveReason reason = LeaveReason::none;
  std::int64_t t_gps_ns = 0;
};

struct ServiceReport {  // a service becoming alive or leaving
  std::string vehicle, service;
  bool alive = true;
  LeaveReason reason = LeaveReason::none;
  std::int64_t t_gps_ns = 0;
};

struct PhaseReport {  // a service's vehicle/status naming another phase
  std::string vehicle, service, phase;
  std::int64_t phase_since_gps_ns = 0, t_gps_ns = 0;
};

using Report = std::variant<NavReport, PeerReport, ServiceReport, PhaseReport>;

struct ServiceView {
  bool alive = false;
  LeaveReason left_reason = LeaveReason::none;
  std::int64_t changed_ns = 0;  // when it became alive or left
  bool status_live = false;
  std::int64_t last_status_ns = 0;  // 0: never sent a status
  std::set<Stream> live_streams;
  ServiceState state = ServiceState::unspecified;
  std::string phase;
  std::int64_t phase_since_gps_ns = 0;
  std::vector<std::pair<std::string, std::uint64_t>> rejections;  // as the service reported them
  std::int64_t heartbeat_period_ns = 0;
};

struct VehicleView {
  std::string role = "deputy";
  bool online = true;  // by its gnss/fix and nav/state peers
  std::int64_t last_heard_ns = 0;
  std::optional<FixStatus> fix;
  std::map<std::string, std::uint64_t, std::less<>> baselines;  // chief: per deputy
  std::uint64_t los = 0, fixes = 0, nav_states = 0, late = 0;
  std::vector<std::string> deputies_used;
  std::optional<NavReport> last_nav;
  std::optional<TruthInput> truth;
  ReasonCounts rejected;  // what the monitor refused of this vehicle's samples
  std::map<std::string, ServiceView, std::less<>> services;
};
using VehicleMap = std::map<std::string, VehicleView, std::less<>>;

class MonitorCore {
 public:
  explicit MonitorCore(CoreConfig config = {});
  // The time origin when the configuration has none (the node calls it when it starts).
  void start(std::int64_t now_gps_ns);

  // Samples, of any vehicle. Each returns false when refused (counted under its reason).
  bool add_fix(const SampleInfo& s, const FixInput& f);
  bool add_baseline(const SampleInfo& s, std::string_view deputy);
  bool add_los(const SampleInfo& s, std::string_view deputy);
  bool add_nav(const SampleInfo& s, const NavInput& n);
  bool add_truth(const SampleInfo& s, const TruthInput& t);
  bool add_status(const SampleInfo& s, const StatusInput& st);
  void add_peer(const PeerInput& p);

  // Status time-outs at `now_gps_ns`; returns the reports since the last call, oldest first.
  std::vector<Report> step(std::int64_t now_gps_ns);

  const CoreConfig& config() const { return config_; }
  const VehicleMap& vehicles() const { return vehicles_; }
  // Refusals of every vehicle, by reason id, plus those without a vehicle to hold them.
  ReasonCounts rejections() const;
  std::int64_t t0_gps_ns() const { return t0_ns_; }
  double seconds_since_t0(std::int64_t t_gps_ns) const;
  std::uint64_t joins() const { return joins_; }
  std::uint64_t leaves() const { return leaves_; }
  std::uint64_t nav_states() const { return nav_states_; }

 private:
  struct Order {  // the newest sample of one (stream, subject)
    std::uint64_t seq = 0;
    std::int64_t stamp_ns = 0;
  };
  struct Rate {  // samples of one stream in the current second
    std::int64_t window_start_ns = 0;
    std::uint32_t count = 0;
  };
  struct Tracking {  // per vehicle, beside its view
    std::map<std::pair<Stream, std::string>, Order, std::less<>> order;
    std::map<Stream, Rate> rate;
  };
  struct Admitted {
    VehicleView* view = nullptr;
    const std::string* id = nullptr;
    bool late = false;
  };

  // The checks every sample passes (names, bounds, flood, staleness, order).
  Admitted admit(const SampleInfo& s, Stream stream);
  bool valid_name(std::string_view name) const;
  void refuse(VehicleView* v, std::string_view reason);
  ServiceView* service(VehicleView& v, std::string_view name);
  void evidence(VehicleView& v, const std::string& vehicle, std::string_view service,
                std::optional<Stream> stream, std::int64_t t_ns);
  // Reports the service left when none of its evidences is live any more.
  void settle(const std::string& vehicle, const std::string& service, ServiceView& sv, LeaveReason reason,
              std::int64_t t_ns);

  CoreConfig config_;
  std::int64_t t0_ns_ = 0;
  VehicleMap vehicles_;
  std::map<std::string, Tracking, std::less<>> tracking_;
  ReasonCounts unattributed_;  // refusals that no vehicle can hold (bad names, beyond the bound)
  std::vector<Report> reports_;
  std::uint64_t joins_ = 0, leaves_ = 0, nav_states_ = 0;
};

}  // namespace coopnav::monitor_service
