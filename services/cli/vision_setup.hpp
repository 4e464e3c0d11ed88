// What `coopnav vision` needs beyond the vision service library: its configuration from a
// scenario (simulation) or from a vehicle file and a camera calibration (flight), and the
// simulated camera, which renders each cooperative epoch's view from the scenario's truth or
// draws the measurement-level LOS. Only this part of the service uses coopnav::sim.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "coopnav/services/vision/node.hpp"
#include "swarm.hpp"

namespace coopnav::cli {

// The paper's IFOV camera (f = 1 / camera_sigma), 320x320 px view on a pan-tilt head, the scenario's
// mounting. rendered: baselines are matched to their own epoch (rendered views are taken at them).
vision_service::Config vision_config_from_scenario(const sim::Scenario& s, bool rendered);

// The calibration file (calibration_override, else the vehicle file's camera.calibration) and the
// vehicle file's camera mounting (else the calibration's extrinsics, else a forward camera).
// Throws std::runtime_error naming what is missing or wrong.
vision_service::Config vision_config_from_vehicle(const std::string& vehicle_file, const std::string& vehicle,
                                                  const std::string& calibration_override);

struct SimulatedCamera {
  bool camera_mode = true;  // rendered frames through the detector; false: measurement-level LOS
  std::string record_dir;   // write every rendered view and its frames.csv line here
  double association_wait_s = 0.8;
};

// Runs the scenario's cooperative epochs through the node until its end or a stop; returns the
// camera part of the closing line ("; camera: F frames, D detected, pixel error RMS R px").
std::string run_simulated_camera(vision_service::Node& node, const swarm::SimContext& ctx,
                                 const SimulatedCamera& cam);

// Where the camera's run comes from: a scenario (its context, clock and span) or a vehicle file and
// a calibration (flight: the system clock unless --clock says otherwise, --duration from now).
struct VisionRun {
  std::optional<swarm::SimContext> sim;
  vision_service::Config config;
  swarm::RunClock clock;
  std::int64_t t0_gps_ns = 0, end_gps_ns = 0;
};

// Throws std::runtime_error naming what is missing or inconsistent.
VisionRun make_vision_run(const swarm::ServiceOptions& opt, const std::string& vehicle_config,
                          const std::string& calibration, bool render);

}  // namespace coopnav::cli
