// Vehicle trajectories as smooth, pure functions of time. A path gives the local
// NED offset from the scenario origin and the 3-2-1 attitude, each with analytic
// time derivatives; `truth_at` turns that into geodetic position, NED velocity and
// acceleration, and the specific force and angular rate a perfect IMU measures
// (Farrell's navigation-frame mechanization run backwards).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "coopnav/sim/truth.hpp"

namespace coopnav::sim {

struct PathSample {
  Eigen::Vector3d r_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned_mps = Eigen::Vector3d::Zero();      // d(r_ned)/dt
  Eigen::Vector3d euler_321_rad = Eigen::Vector3d::Zero();  // heading, pitch, roll
  Eigen::Vector3d euler_rate_321_radps = Eigen::Vector3d::Zero();
};

class Path {
 public:
  virtual ~Path() = default;
  virtual PathSample at(double t_s) const = 0;
};

struct GeodeticOrigin {
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;
};

// Full truth of a path at time t. Local NED offsets map to geodetic coordinates
// with the origin's radii of curvature; velocity and acceleration are the exact
// derivatives of that geodetic trajectory, so a perfect IMU integrated by a
// correct mechanization reproduces it.
TruthState truth_at(const Path& path, const GeodeticOrigin& origin, double t_s);

// --- path kinds -------------------------------------------------------------

// Straight line from r0 along a horizontal course at constant speed, with an
// optional lateral sinusoid (the paper's "quasi-straight line"), a heading that is
// constant or rotates at a constant rate, and small pitch/roll sinusoids.
struct LineParams {
  Eigen::Vector3d r0_ned_m = Eigen::Vector3d::Zero();
  double course_rad = 0.0;  // direction of travel, from north, clockwise
  double speed_mps = 0.0;
  double lateral_amplitude_m = 0.0;  // sinusoidal deviation across the course
  double lateral_period_s = 60.0;
  double heading0_rad = 0.0;
  double heading_period_s = 0.0;  // 0: constant heading; else one full turn per period
  double pitch_amplitude_rad = 0.0, pitch_period_s = 50.0;
  double roll_amplitude_rad = 0.0, roll_period_s = 35.0;
};
std::unique_ptr<Path> make_line(const LineParams& p);

// Horizontal circle around a centre at constant speed, heading along the tangent
// (or fixed when `fixed_heading` is set).
struct CircleParams {
  Eigen::Vector3d centre_ned_m = Eigen::Vector3d::Zero();
  double radius_m = 50.0;
  double period_s = 120.0;
  double phase0_rad = 0.0;
  bool fixed_heading = false;
  double heading_rad = 0.0;
};
std::unique_ptr<Path> make_circle(const CircleParams& p);

// A path offset from another by a constant NED vector (a deputy flying in
// formation, or a parallel track). Attitude follows `attitude_from` when given.
std::unique_ptr<Path> make_offset(std::shared_ptr<const Path> base, const Eigen::Vector3d& offset_ned_m);

}  // namespace coopnav::sim
