// A camera on a pan-tilt head, aimed at a deputy's predicted line of sight: the head's CRF is the
// chief's CRF turned so that its boresight points along the aim. The simulator's camera chain and
// the vision service both measure in the head's frame and report in the chief's.
#pragma once

#include <Eigen/Core>

#include "coopnav/vision/azel.hpp"

namespace coopnav::vision {

// C_crf_head for a head aimed along u_crf (chief CRF): its columns are the head's CRF axes
// (boresight, right, down) in the chief's CRF, so v_crf = C v_head. Boresight (1, 0, 0) gives I;
// the head's right axis stays horizontal in the chief's CRF.
Eigen::Matrix3d head_rotation(const Eigen::Vector3d& u_crf);

struct ChiefAzEl {
  Eigen::Vector2d azel_rad = Eigen::Vector2d::Zero();  // eq. (9) in the chief's CRF
  Eigen::Matrix2d cov_rad2 = Eigen::Matrix2d::Zero();
};

// An (Az, El) measured in the head's CRF, and its covariance, in the chief's CRF: the covariance
// goes through the Jacobian of that change of frame (central differences, azimuth wrapped).
ChiefAzEl azel_in_chief_crf(const Eigen::Matrix3d& C_crf_head, const AzEl& head,
                            const Eigen::Matrix2d& cov_head_rad2);

}  // namespace coopnav::vision
