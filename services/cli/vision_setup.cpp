#include "vision_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "coopnav/core/units.hpp"
#include "coopnav/services/log.hpp"
#include "coopnav/sim/trajectory.hpp"
#include "coopnav/vision/azel.hpp"
#include "coopnav/vision/calibration_io.hpp"
#include "coopnav/vision/frame_source.hpp"
#include "coopnav/vision/renderer.hpp"
#include "vehicle_config.hpp"

namespace coopnav::cli {
namespace {

constexpr int kViewPx = 320;

}  // namespace

vision_service::Config vision_config_from_scenario(const sim::Scenario& s, bool rendered) {
  vision_service::Config c;
  const double ifov_rad = core::deg_to_rad(s.cooperative.camera_sigma_deg);
  c.camera.fx_px = c.camera.fy_px = 1.0 / ifov_rad;
  c.camera.cx_px = c.camera.cy_px = 0.5 * (kViewPx - 1);
  c.camera.width_px = c.camera.height_px = kViewPx;
  c.camera.r_sc_b_m = s.cooperative.r_sc_b_m;
  c.camera.C_bc_cv = vision::C_cv_crf() * sim::camera_C_bc(s.cooperative);
  if (rendered) c.baseline_match_ns = 1'000'000;
  return c;
}

vision_service::Config vision_config_from_vehicle(const std::string& vehicle_file, const std::string& vehicle,
                                                  const std::string& calibration_override) {
  const VehicleConfig v = load_vehicle_config(vehicle_file);
  if (v.vehicle != vehicle)
    throw std::runtime_error(vehicle_file + " configures '" + v.vehicle + "', not '" + vehicle + "'");
  const std::string cal = !calibration_override.empty() ? calibration_override : v.camera_calibration;
  if (cal.empty())
    throw std::runtime_error("no camera calibration: give --calibration FILE or camera.calibration in " +
                             vehicle_file);
  vision_service::Config c;
  c.camera = vision::read_calibration(cal);  // throws CalibrationError naming the file and field
  if (const auto bad = vision::validate(c.camera)) throw std::runtime_error(cal + ": " + *bad);
  if (v.camera_mounting_given || !c.camera.extrinsics_from_file) {
    c.camera.C_bc_cv = vision::C_cv_crf() * v.filter.C_bc;
    c.camera.r_sc_b_m = v.filter.r_sc_b_m;
  }
  c.camera_id = v.camera_id;
  return c;
}

std::string run_simulated_camera(vision_service::Node& node, const swarm::SimContext& ctx,
                                 const SimulatedCamera& cam) {
  vision_service::Core& core = node.core();
  vision::RendererParams rp;
  rp.seed = ctx.seed * 104729 + 3;
  rp.cloud_cover = 0.3;
  const vision::FrameRenderer renderer(core.config().camera, rp);
  std::ofstream index;
  if (!cam.record_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cam.record_dir, ec);
    index.open(std::filesystem::path(cam.record_dir) / "frames.csv");
    if (ec || !index)
      throw std::runtime_error("--record " + cam.record_dir + ": cannot create the folder or its frames.csv");
    index << "# file,t_gps_ns,deputy,head_az_rad,head_el_rad,true_u_px,true_v_px\n";
  }
  const auto& coop = ctx.streams.cooperative;
  const double t_start = std::max(0.0, ctx.now_s());
  std::size_t i = 0;
  while (i < coop.size() && coop[i].t_s < t_start) ++i;
  vision::RenderedFrame view;
  std::uint64_t frame = 0, recorded = 0, with_truth = 0;
  double sum_sq_err_px2 = 0.0;
  while (!swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s + cam.association_wait_s + 0.5) break;
    node.step();
    for (; i < coop.size() && coop[i].t_s <= now - cam.association_wait_s; ++i) {
      const sim::CooperativeMeasurement& c = coop[i];
      const std::int64_t t_ns = ctx.gps_ns_at(c.t_s);
      if (!cam.camera_mode) {  // az/el drawn from truth with the scenario's camera errors
        if (!core.associated(c.deputy_id, t_ns)) continue;
        vision_service::LosOutput l;
        l.deputy = c.deputy_id;
        l.camera = core.config().camera_id;
        l.t_gps_ns = t_ns;
        l.az_rad = c.az_rad;
        l.el_rad = c.el_rad;
        l.u_los_crf = vision::crf_from_azel({c.az_rad, c.el_rad});  // eq. (9) inverted
        l.cov_azel_rad2 = c.cov_azel_rad2;
        l.score = 1.0;
        l.state = vision::TrackState::tracking;
        l.frame_index = ++frame;
        node.publish(l, "sim-camera");
        continue;
      }
      // The head points at the prediction; the view is rendered from the true geometry.
      const auto head = core.aim(c.deputy_id, t_ns);
      if (!head) continue;
      const vision::CameraModel head_view = core.view_camera(*head);
      const sim::TruthState x = sim::truth_at(*ctx.scenario.chief().path, ctx.scenario.origin, c.t_s);
      vision::RenderDeputy d;
      d.deputy_id = 1;
      d.r_cd_cv_m = head_view.C_bc_cv * (x.q_nb.conjugate() * c.true_r_sd_ned_m - head_view.r_sc_b_m);
      d.span_m = core.config().deputy_span_m;
      d.yaw_rad = 0.3 + 0.05 * c.t_s;
      d.darkness = 0.6;
      renderer.render_into(view, static_cast<std::int64_t>(frame++), {d});
      vision_service::FrameInput f;
      f.image = view.image;
      f.t_gps_ns = t_ns;
      f.index = static_cast<std::int64_t>(frame);
      f.deputies = {c.deputy_id};
      f.head_azel_rad = *head;
      const vision_service::FrameOutcome out = node.process(f);
      for (const auto& los : out.los) {
        sum_sq_err_px2 += (los.pixel_px - view.truth.front().pixel_px).squaredNorm();
        ++with_truth;
      }
      if (index.is_open()) {
        const std::string file = std::to_string(t_ns) + "_" + c.deputy_id + ".png";
        std::string err;
        if (vision::write_image((std::filesystem::path(cam.record_dir) / file).string(), view.image, &err)) {
          const Eigen::Vector2d& tp = view.truth.front().pixel_px;
          char line[200];
          std::snprintf(line, sizeof line, ",%lld,%s,%.12f,%.12f,%.4f,%.4f\n", static_cast<long long>(t_ns),
                        c.deputy_id.c_str(), head->x(), head->y(), tp.x(), tp.y());
          index << file << line << std::flush;
          ++recorded;
        } else {
          services::log_warning("vision", "--record: " + err);
        }
      }
    }
    swarm::nap_ms(5);
  }
  if (!cam.camera_mode) return {};
  char buf[256];
  std::string out;
  if (recorded > 0) out += "; recorded " + std::to_string(recorded) + " frames in " + cam.record_dir;
  const vision_service::CoreStats& st = core.stats();
  std::snprintf(buf, sizeof buf, "; camera: %llu frames, %llu detected, pixel error RMS %.3f px",
                static_cast<unsigned long long>(st.frames_searched),
                static_cast<unsigned long long>(st.detected),
                with_truth > 0 ? std::sqrt(sum_sq_err_px2 / static_cast<double>(with_truth)) : 0.0);
  return out + buf;
}

}  // namespace coopnav::cli

namespace coopnav::cli {

VisionRun make_vision_run(const swarm::ServiceOptions& opt, const std::string& vehicle_config,
                          const std::string& calibration, bool render) {
  VisionRun r;
  if (!opt.scenario.empty()) {
    if (!vehicle_config.empty())
      throw std::runtime_error("--vehicle-config and --scenario exclude each other");
    r.sim = swarm::load_sim(opt, true);
    if (r.sim->scenario.chief().id != opt.vehicle)
      throw std::runtime_error("the camera is on the chief '" + r.sim->scenario.chief().id + "', not on '" +
                               opt.vehicle + "'");
    r.config = vision_config_from_scenario(r.sim->scenario, render);
    r.clock = r.sim->clock;
    r.t0_gps_ns = r.sim->t0_gps_ns;
    r.end_gps_ns = r.sim->gps_ns_at(r.sim->scenario.duration_s + 1.0);
    return r;
  }
  if (vehicle_config.empty())
    throw std::runtime_error(
        "without --scenario, give --vehicle-config FILE (the camera's mounting and calibration) and "
        "--frames");
  if (render)
    throw std::runtime_error(
        "without --scenario there is nothing to render: give --frames images:DIR, video:FILE or camera:N");
  r.config = vision_config_from_vehicle(vehicle_config, opt.vehicle, calibration);
  r.clock = swarm::RunClock::parse(opt.clock == "sim:scenario" ? "system" : opt.clock, 0);
  r.t0_gps_ns = r.clock.now_gps_ns();
  r.end_gps_ns = opt.duration_s > 0.0 ? r.t0_gps_ns + std::llround(opt.duration_s * 1e9) : INT64_MAX;
  return r;
}

}  // namespace coopnav::cli
