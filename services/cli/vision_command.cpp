// coopnav vision: the chief camera's line of sight to each deputy -> coopnav/vision/los, by the
// vision service library (services/vision: core, bus adapter, frame feed). Simulated with
// --scenario (each cooperative epoch's view rendered from truth, or --los measurement), or in
// flight from a vehicle file and a camera calibration with --frames images:DIR|video:FILE|camera:N.
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>

#include "commands.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/services/vision/frame_feed.hpp"
#include "vision_setup.hpp"

namespace coopnav::cli {
namespace {

struct VisionOptions {
  swarm::ServiceOptions service;
  double association_wait_s = 0.8;
  std::string los = "camera";     // camera | measurement
  std::string frames = "render";  // render | images:DIR | video:FILE | camera:N
  std::string record_dir;
  std::int64_t video_start_gps_ns = -1;
  double fps = 1.0;
  std::string vehicle_config, calibration;
};

int fail(const std::string& why) {
  services::log_error("vision", why);
  return 2;
}

int run_vision(const VisionOptions& o) {
  const swarm::ServiceOptions& opt = o.service;
  swarm::install_stop_handlers();
  const bool render = o.frames == "render", camera_mode = o.los == "camera";
  if (!render && !camera_mode) return fail("--frames " + o.frames + " needs --los camera");
  if (!o.record_dir.empty() && (!render || !camera_mode))
    return fail("--record needs --frames render and --los camera");
  VisionRun run = make_vision_run(opt, o.vehicle_config, o.calibration, render);
  const std::optional<swarm::SimContext>& ctx = run.sim;
  vision_service::Config& config = run.config;
  const swarm::RunClock clock = run.clock;
  const std::int64_t t0_ns = run.t0_gps_ns, end_ns = run.end_gps_ns;
  std::optional<vision_service::FrameFeed> feed;
  if (!render) {
    vision_service::FeedOptions fo;
    fo.spec = o.frames;
    fo.t0_gps_ns =
        o.frames.rfind("video:", 0) == 0 && o.video_start_gps_ns >= 0 ? o.video_start_gps_ns : t0_ns;
    fo.period_ns = std::llround(1e9 / o.fps);
    fo.clock = [clock] { return clock.now_gps_ns(); };
    try {
      feed.emplace(fo);
    } catch (const std::invalid_argument& e) {
      return fail(e.what());
    }
  }
  const bus::BusOptions bo = swarm::bus_options(opt, clock, opt.vehicle);
  config.max_future_ns = bo.max_future_ns;
  config.association_wait_ns = std::llround(o.association_wait_s * 1e9);
  bus::Bus bus(bo);
  vision_service::Core core(config, [&bus] { return bus.now_gps_ns(); });
  vision_service::Node node(bus, core, {.service = "vision", .software_version = COOPNAV_VERSION});
  const std::string from = !camera_mode ? "measurement level"
                           : render     ? "rendered frames (detector)"
                                        : "frames " + o.frames + " (detector)";
  const std::string setup = ctx ? "scenario " + opt.scenario : "vehicle file " + o.vehicle_config;
  services::log_info("vision", services::printf_string("%s camera on %s domain %d, clock %s, %s, LOS from %s",
                                                       opt.vehicle.c_str(), opt.dds.c_str(), opt.domain,
                                                       clock.spec().c_str(), setup.c_str(), from.c_str()));

  std::string camera_line;  // the frames' (or the simulated camera's) summary
  if (!feed) {
    camera_line = run_simulated_camera(
        node, *ctx,
        {.camera_mode = camera_mode, .record_dir = o.record_dir, .association_wait_s = o.association_wait_s});
  } else {
    const auto r = vision_service::run_feed(
        node, *feed, end_ns, [] { return !swarm::stop_requested(); }, [] { swarm::nap_ms(5); });
    camera_line = vision_service::feed_summary(core, *feed, r, o.frames);
  }
  node.publish_status(true);
  for (const auto& [why, n] : core.stats().miss_reasons)
    camera_line += "; missed " + std::to_string(n) + ": " + why;
  std::string rejected;
  for (const auto& [why, n] : core.rejections()) rejected += " " + why + " " + std::to_string(n);
  services::log_info("vision",
                     services::printf_string("%s done:%s%s; rejected:%s; phase %s", opt.vehicle.c_str(),
                                             vision_service::los_summary(node).c_str(), camera_line.c_str(),
                                             rejected.empty() ? " none" : rejected.c_str(),
                                             vision_service::to_string(core.phase())));
  return 0;
}

}  // namespace

void add_vision_command(CLI::App& app, Registry& registry) {
  auto o = std::make_shared<VisionOptions>();
  CLI::App* cmd = app.add_subcommand(
      "vision", "chief camera LOS per deputy (detector and tracker on camera frames) -> vision/los");
  swarm::add_service_options(*cmd, o->service);
  cmd->get_option("--scenario")->required(false);  // a vehicle file and a calibration replace it in flight
  cmd->add_option(
         "--vehicle-config", o->vehicle_config,
         "a real vehicle's file (deploy/vehicles/*.yaml: camera.calibration, camera mounting) instead of "
         "a scenario; needs --frames, runs on the system clock unless --clock says otherwise")
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", o->calibration,
                  "camera calibration (OpenCV YAML, ROS camera_info, Kalibr camchain) "
                  "instead of the vehicle file's camera.calibration")
      ->check(CLI::ExistingFile);
  cmd->add_option("--association-wait", o->association_wait_s,
                  "seconds of run time to wait for a deputy's baseline")
      ->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--los", o->los,
                  "camera (frames through the detector and tracker, search windows from cdgnss/baseline and "
                  "nav/state) | measurement (az/el drawn from truth with the scenario's camera errors)")
      ->check(CLI::IsMember({"camera", "measurement"}));
  cmd->add_option(
         "--frames", o->frames,
         "render (the chief's view rendered from the scenario) | images:DIR (name order; stamps, deputy "
         "and head pointing from DIR/frames.csv 'file,t_gps_ns,deputy,head_az_rad,head_el_rad[,true_u_px,"
         "true_v_px]', else the file name as GPS ns, else start + index / --fps) | video:FILE (an "
         "optional FILE.csv keyed by frame index) | camera:N (V4L2 device N, stamped by --clock at the grab)")
      ->capture_default_str();
  cmd->add_option("--record", o->record_dir,
                  "with --frames render: write every rendered view to DIR as T_DEPUTY.png and "
                  "DIR/frames.csv (replayable with --frames images:DIR)");
  cmd->add_option("--video-start-gps-ns", o->video_start_gps_ns,
                  "GPS ns of a video's first frame (default: the start)");
  cmd->add_option("--fps", o->fps, "frame rate for stamps a video or image folder does not carry")
      ->check(CLI::Range(0.001, 10000.0))
      ->capture_default_str();
  cmd->callback([&registry, o] {
    registry.action = [o] {
      try {
        return run_vision(*o);
      } catch (const std::exception& e) {
        return fail(e.what());
      }
    };
  });
}

}  // namespace coopnav::cli
