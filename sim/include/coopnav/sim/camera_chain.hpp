// The cooperative measurement's camera half through the real chain. For each
// cooperative epoch and deputy, the chief's camera view is rendered from truth (vision's
// renderer), a search window is predicted from the measurement's baseline (CDGNSS) and the
// cooperative filter's attitude estimate, and the detector/tracker's pixel and its covariance,
// mapped to Az/El (eq. 9), replace the truth-drawn LOS.
//
// Camera: the paper's IFOV (f = 1 / camera_sigma), no distortion, 320x320 px view. The paper's
// deputies sit up to 35 deg off the boresight (cases 2 and 3 assume an omnidirectional
// camera), so each deputy is viewed by a pan-tilt head pointed at its predicted LOS; the head's
// rotation is known, the measured pixel carries the prediction error. Used by the batch runner
// (--fidelity full) and by the simulated `coopnav vision` service.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "coopnav/sim/scenario.hpp"
#include "coopnav/sim/sensors.hpp"
#include "coopnav/vision/image.hpp"
#include "coopnav/vision/tracker.hpp"

namespace coopnav::sim {

// The detection behind the last measure() call.
struct CameraObservation {
  bool measured = false;
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  // in the head's view
  Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Zero();
  double score = 0.0, size_px = 0.0;
  vision::TrackState state = vision::TrackState::lost;
  std::string reason;  // why not measured
  std::int64_t frame_index = 0;
  std::optional<Eigen::Vector2d> truth_pixel_px;  // rendered frames only
};

struct CameraChainStats {
  std::uint64_t frames = 0, measured = 0, missed = 0;
  double sum_sq_pixel_err_px2 = 0.0;  // detection minus rendered truth, measured frames
  double sum_nees_px = 0.0;           // e^T cov_px^-1 e (2 dof: 2 when consistent)
  double sum_sq_los_err_rad2 = 0.0;   // Az/El error against the exact LOS (both axes)
};

class CameraChain {
 public:
  CameraChain(const Scenario& s, std::uint64_t seed);
  ~CameraChain();
  CameraChain(const CameraChain&) = delete;
  CameraChain& operator=(const CameraChain&) = delete;

  // Replaces m.az_rad/el_rad/cov_azel_rad2 by the detection in the rendered frame. q_nb_est and
  // P_att_rad2: the filter's attitude and its error covariance (rho, NED). False when the
  // deputy was not measured (the measurement is then not fused).
  bool measure(CooperativeMeasurement& m, const Eigen::Quaterniond& q_nb_est,
               const Eigen::Matrix3d& P_att_rad2);

  // The same detection in a frame that was not rendered here (camera device, video, image
  // folder), taken with the head's boresight at head_azel_rad (Az/El in the chief's CRF, as the
  // head reports it). Uses m's deputy_id, t_s, r_sd_ned_m and cov_r_sd_ned_m2 only; no truth
  // statistics. A frame of the wrong size or type is not measured (last().reason says why).
  bool measure_frame(CooperativeMeasurement& m, const Eigen::Quaterniond& q_nb_est,
                     const Eigen::Matrix3d& P_att_rad2, const vision::Image& frame, std::int64_t t_frame_ns,
                     const Eigen::Vector2d& head_azel_rad);

  // The frame behind the last measure() call and the head's boresight it was taken with (for
  // recording frames that measure_frame() can replay).
  const vision::Image& last_image() const;
  const Eigen::Vector2d& last_head_azel_rad() const;
  int view_size_px() const;

  const CameraChainStats& stats() const { return stats_; }
  const CameraObservation& last() const { return last_; }

 private:
  bool detect(CooperativeMeasurement& m, const Eigen::Quaterniond& q_nb_est,
              const Eigen::Matrix3d& P_att_rad2, const vision::Image& frame, std::int64_t t_ns,
              const Eigen::Matrix3d& R_head);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CameraChainStats stats_;
  CameraObservation last_;
};

}  // namespace coopnav::sim
