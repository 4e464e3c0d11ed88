// coopnav::core: the units, rotations, Earth frames and constants, and the line-of-sight angles
// (eq. 9 of Causa & Fasano 2021) that every coopnav library shares. Each is defined here once;
// gnss, estimator, vision, sim and services include these headers instead of keeping copies.
//
// Naming rule (all of coopnav):
// - C_ab is the rotation matrix that takes a vector from frame b to frame a: v_a = C_ab v_b,
//   and C_ba = C_ab^T. So C_nb takes body vectors to NED, C_en takes NED vectors to ECEF.
//   The paper writes the same matrices with the frames the other way up: its C_b^n is our C_nb.
//   q_ab is the unit quaternion of C_ab (q_nb: body -> NED).
// - r_xy_f is the vector from point x to point y written in frame f: r_sd_ned is chief (s) ->
//   deputy (d) in NED, r_sc_b the chief's IMU -> camera lever arm in body axes.
// - A quantity's unit is the suffix of its name: _m, _mps, _mps2, _rad, _radps, _deg, _s, _ns,
//   and squares for covariances (_m2, _rad2). Angles are radians inside the code; degrees appear
//   only where files, options and printed lines are read or written (units.hpp converts).
// - Frames: n or ned (local north, east, down), e or ecef (WGS84 Earth-centred, Earth-fixed),
//   b (body: forward, right, down), c or crf (the paper's camera frame: boresight, right, down),
//   cv (OpenCV camera axes: right, down, boresight).
#pragma once

#include "coopnav/core/earth.hpp"
#include "coopnav/core/frames.hpp"
#include "coopnav/core/line_of_sight.hpp"
#include "coopnav/core/rotation.hpp"
#include "coopnav/core/units.hpp"
