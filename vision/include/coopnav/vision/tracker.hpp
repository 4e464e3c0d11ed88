// Per-frame deputy measurement: a search window per deputy from its prediction, detection in the
// windows (full-frame acquisition for deputies that are lost), global Mahalanobis-gated assignment
// of detections to deputy IDs, one track per deputy (tracking / coasting / lost / reacquired),
// and for each measured deputy its pixel, Az/El (eq. 9) and their covariances.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "coopnav/core/units.hpp"
#include "coopnav/vision/azel.hpp"
#include "coopnav/vision/camera_model.hpp"
#include "coopnav/vision/detector.hpp"
#include "coopnav/vision/image.hpp"
#include "coopnav/vision/search_window.hpp"

namespace coopnav::vision {

class TemporalBackground;

enum class TrackState {
  tracking,    // measured in this frame, and in the previous one
  reacquired,  // measured in this frame after having been lost
  coasting,    // not measured in this frame, not yet lost
  lost,        // not measured for frames_to_lost frames, or out of view
};
const char* to_string(TrackState state);

struct DeputyObservation {
  int deputy_id = 0;
  std::int64_t t_gps_ns = 0;  // frame time (camera stamp + calibration time offset)
  TrackState state = TrackState::lost;
  bool measured = false;  // the fields below hold a measurement
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Zero();
  AzEl azel;
  Eigen::Matrix2d cov_azel_rad2 = Eigen::Matrix2d::Zero();
  double score = 0.0;
  std::string reason;  // why not measured (out of view, no detection in gate, invalid prediction)
};

struct FrameResult {
  std::string error;                            // the whole frame was unusable (empty, wrong size or type)
  std::vector<DeputyObservation> observations;  // one per prediction, in prediction order
  int detections = 0;                           // candidates found over all windows
  bool full_frame_search = false;
  bool ok() const { return error.empty(); }
};

struct TrackerParams {
  DetectorParams detector;
  double gate_chi2 = 11.83;  // 2 dof, 99.73 %
  int frames_to_lost = 3;
  bool full_frame_when_lost = true;
  double window_sigma_scale = 3.0;
  // A lost deputy's gate adds this attitude sigma (per axis) to the prediction's: a track lost
  // because the attitude estimate is confidently wrong (e.g. a heading held by a biased
  // magnetometer, before any cooperative update) is reacquired when the camera sees it again.
  double lost_attitude_sigma_rad = core::deg_to_rad(5.0);
};

class DeputyTracker {
 public:
  DeputyTracker(const CameraModel& camera, const TrackerParams& params = {});
  ~DeputyTracker();

  // t_frame_ns: the frame's camera stamp in GPS time. background: the temporal history for
  // ground clutter (its newest frame must be `frame`), or null for the sky.
  FrameResult process(const Image& frame, std::int64_t t_frame_ns,
                      const std::vector<DeputyPrediction>& predictions,
                      const TemporalBackground* background = nullptr);

  TrackState state(int deputy_id) const;  // lost for an unknown deputy

  // A camera on a pan-tilt head (or re-calibrated in flight): body -> camera rotation for the
  // frames that follow, v_cv = C_bc_cv * v_b.
  void set_extrinsics(const Eigen::Matrix3d& C_bc_cv) { camera_.C_bc_cv = C_bc_cv; }

 private:
  struct Track {
    TrackState state = TrackState::lost;
    int misses = 1 << 20;
  };
  CameraModel camera_;
  TrackerParams params_;
  SmallTargetDetector detector_;
  DetectionResult scratch_;
  std::map<int, Track> tracks_;
};

}  // namespace coopnav::vision
