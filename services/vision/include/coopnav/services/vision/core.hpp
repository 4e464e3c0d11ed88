// The vision service's core: the chief camera's line of sight to each deputy, from the deputy's
// CDGNSS baseline and the chief's attitude (the search window) and a camera frame (the detector
// and tracker of coopnav::vision). Typed inputs and outputs, no bus, no messages: the bus adapter
// (node.hpp) decodes cdgnss/baseline and nav/state into the inputs below and encodes LosOutput as
// vision/los. Its state is what it holds: baselines per deputy, attitudes by epoch, one tracker
// per deputy, the rejections counted per reason id, and the phase.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/vision/camera_model.hpp"
#include "coopnav/vision/image.hpp"
#include "coopnav/vision/tracker.hpp"

namespace coopnav::vision_service {

// Stable reason ids of everything the service refuses or cannot measure (vehicle/status).
namespace reason {
inline constexpr const char* wrong_vehicle = "vision.wrong_vehicle";  // input from another vehicle
inline constexpr const char* sequence_regression =
    "vision.sequence_regression";  // duplicate or second writer
inline constexpr const char* inbox_overflow =
    "vision.inbox_overflow";                                      // more than the inbox holds between steps
inline constexpr const char* from_future = "vision.from_future";  // stamped beyond now + max_future
inline constexpr const char* baseline_invalid =
    "vision.baseline_invalid";                                          // NaN/Inf, no deputy, bad covariance
inline constexpr const char* baseline_stale = "vision.baseline_stale";  // older than baseline_keep
inline constexpr const char* baseline_late = "vision.baseline_late";    // behind frames already processed
inline constexpr const char* baseline_duplicate = "vision.baseline_duplicate";
inline constexpr const char* baseline_flood = "vision.baseline_flood";  // closer than min_baseline_spacing
inline constexpr const char* too_many_deputies = "vision.too_many_deputies";
inline constexpr const char* attitude_invalid =
    "vision.attitude_invalid";  // quaternion not unit or not finite
inline constexpr const char* attitude_covariance_invalid = "vision.attitude_covariance_invalid";
inline constexpr const char* attitude_stale = "vision.attitude_stale";
inline constexpr const char* attitude_duplicate = "vision.attitude_duplicate";
inline constexpr const char* bad_frame = "vision.bad_frame";        // empty, wrong size or type
inline constexpr const char* no_baseline = "vision.no_baseline";    // no baseline near the frame
inline constexpr const char* no_attitude = "vision.no_attitude";    // no usable nav/state yet
inline constexpr const char* no_detection = "vision.no_detection";  // searched, not found
}  // namespace reason

struct Config {
  // Intrinsics, the body -> camera mounting (C_bc_cv, r_sc_b_m) and the camera's time offset.
  vision::CameraModel camera;
  std::string camera_id = "cam0";
  vision::TrackerParams tracker;
  double deputy_span_m = 0.65;                        // rotor tip to tip
  std::int64_t association_wait_ns = 800'000'000;     // a frame is searched this long after its stamp
  std::int64_t baseline_match_ns = 500'000'000;       // the deputy's nearest baseline within this
  std::int64_t baseline_keep_ns = 10'000'000'000;     // a deputy without a baseline for this long has left
  std::int64_t min_baseline_spacing_ns = 50'000'000;  // closer baselines of one deputy are a flood
  std::int64_t attitude_keep_ns = 20'000'000'000;
  std::int64_t attitude_max_age_ns = 30'000'000'000;  // extrapolated no further than this
  std::int64_t max_future_ns = 2'000'000'000;
  std::size_t max_deputies = 64;
  // How fast the chief's attitude may change (the paper's attitude sinusoids reach 0.18 deg/s): it
  // widens the window when nav/state is late or the estimator is down.
  double attitude_rate_bound_radps = core::deg_to_rad(0.5);
};

// One cdgnss/baseline: chief -> deputy in NED, covariance as its upper triangle (xx xy xz yy yz zz).
struct BaselineInput {
  std::string deputy;
  std::int64_t t_gps_ns = 0;
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();
  std::vector<double> cov_upper_m2;
};

// What nav/state carries for the camera: q_nb (body -> NED) and the error covariance with its labels,
// either the full matrix (rows = cols = labels) or its diagonal (cols <= 1, one value per label).
struct NavStateInput {
  std::int64_t t_gps_ns = 0;
  std::array<double, 4> q_nb_wxyz{1.0, 0.0, 0.0, 0.0};
  std::vector<std::string> labels;
  std::uint64_t cov_rows = 0, cov_cols = 0;
  std::vector<double> cov_values;
};

struct Attitude {
  std::int64_t t_gps_ns = 0;
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d P_att_rad2 = Eigen::Matrix3d::Identity();  // rho_n rho_e rho_d (eq. 6)
};

// The attitude and its rho block, or the reason id it is refused for.
struct AttitudeOrReason {
  std::optional<Attitude> attitude;
  const char* reason = nullptr;
};
AttitudeOrReason attitude_from(const NavStateInput& n);

struct FrameInput {
  vision::Image image;        // mono8, the camera's resolution
  std::int64_t t_gps_ns = 0;  // camera stamp (the calibration's time offset is added)
  std::int64_t index = 0;
  std::string name;                   // for messages
  std::vector<std::string> deputies;  // to search; empty: every deputy with a baseline near the frame
  // Boresight of a pan-tilt head (Az/El in the chief's CRF, eq. 9); none: the body-fixed camera.
  std::optional<Eigen::Vector2d> head_azel_rad;
};

struct LosOutput {
  std::string deputy, camera;
  std::int64_t t_gps_ns = 0;
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  // in the head's view
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Zero();
  Eigen::Vector3d u_los_crf = Eigen::Vector3d::UnitX();  // chief CRF
  double az_rad = 0.0, el_rad = 0.0;                     // eq. (9), chief CRF
  Eigen::Matrix2d cov_azel_rad2 = Eigen::Matrix2d::Zero();
  double score = 0.0, blob_size_px = 0.0;
  vision::TrackState state = vision::TrackState::lost;
  std::uint64_t frame_index = 0;
};

struct FrameOutcome {
  std::vector<LosOutput> los;
  std::string bad_frame;  // why the whole frame was refused (empty: it was searched)
  std::vector<std::pair<std::string, std::string>> missed;  // deputy, detector's reason
};

enum class Phase { waiting_for_attitude, waiting_for_baseline, searching, tracking };
const char* to_string(Phase p);

struct CoreStats {
  std::uint64_t frames_searched = 0, detected = 0, bad_frames = 0;
  std::map<std::string, std::uint64_t> miss_reasons;  // detector's reason text -> count
};

class Core {
 public:
  // now_gps_ns: the service's clock (the bus clock), for staleness and the association wait.
  Core(Config config, std::function<std::int64_t()> now_gps_ns);
  ~Core();
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  // Each returns the reason id it was refused for, or nullptr when accepted.
  const char* on_baseline(const BaselineInput& b);
  const char* on_nav_state(const NavStateInput& n);

  // Whether a frame stamped t is due (the clock association_wait past it).
  bool due(std::int64_t t_gps_ns) const;
  // Where a pan-tilt head looks for `deputy` at t: the predicted LOS (Az/El, chief CRF), or nullopt
  // (counted: no_baseline, no_attitude).
  std::optional<Eigen::Vector2d> aim(const std::string& deputy, std::int64_t t_gps_ns);
  // Whether `deputy` has a baseline near t (a simulation's measurement-level LOS); counted when not.
  bool associated(const std::string& deputy, std::int64_t t_gps_ns);
  // The camera model of a view taken with the head at head_azel_rad (for rendering such a view).
  vision::CameraModel view_camera(const Eigen::Vector2d& head_azel_rad) const;
  FrameOutcome process(const FrameInput& frame);

  // Forgets what the clock has left behind (or, after a jump back, ahead) and updates the phase.
  void tick();
  // A refusal found outside the core (the adapter's checks): counted under `reason`.
  void count(const char* reason, const std::string& deputy = {});

  Phase phase() const { return phase_; }
  std::int64_t phase_since_gps_ns() const { return phase_since_ns_; }
  const std::map<std::string, std::uint64_t>& rejections() const { return rejections_; }
  // Per deputy and reason id (deputies that were named).
  const std::map<std::string, std::map<std::string, std::uint64_t>>& deputy_rejections() const {
    return deputy_rejections_;
  }
  std::vector<std::string> deputies() const;  // with a baseline kept
  const CoreStats& stats() const { return stats_; }
  const Config& config() const { return config_; }
  std::int64_t now_gps_ns() const { return now_(); }

 private:
  struct Deputy;
  std::optional<Attitude> attitude_at(std::int64_t t_ns) const;
  void expire();
  void update_phase();
  Config config_;
  std::function<std::int64_t()> now_;
  std::map<std::string, std::unique_ptr<Deputy>> deputies_;
  std::map<std::int64_t, Attitude> attitudes_;
  std::int64_t newest_frame_ns_ = INT64_MIN;
  std::map<std::string, std::uint64_t> rejections_;
  std::map<std::string, std::map<std::string, std::uint64_t>> deputy_rejections_;
  CoreStats stats_;
  Phase phase_ = Phase::waiting_for_attitude;
  std::int64_t phase_since_ns_ = 0;
  std::uint64_t frame_counter_ = 0;
};

}  // namespace coopnav::vision_service
