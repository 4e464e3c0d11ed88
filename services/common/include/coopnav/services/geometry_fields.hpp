// coopnav.v1 geometry fields from Eigen, at the bus edge: a 3-vector, and a 3x3 covariance as the
// upper triangle row by row (xx, xy, xz, yy, yz, zz), as coopnav.v1.Covariance3 holds it.
#pragma once

#include <Eigen/Core>

#include "coopnav/v1/common.pb.h"

namespace coopnav::services {

inline void set_vector(v1::Vector3* out, const Eigen::Vector3d& v) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

inline void set_covariance(v1::Covariance3* out, const Eigen::Matrix3d& P) {
  out->clear_upper();
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) out->add_upper(P(r, c));
}

}  // namespace coopnav::services
