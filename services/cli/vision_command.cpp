// coopnav vision: the chief camera's line of sight to each deputy -> coopnav/vision/los.
// Simulated from the scenario (default --los camera): for every cooperative epoch the chief's
// camera view of the deputy is rendered from truth (vision renderer), the search window comes
// from the deputy's cdgnss/baseline and the chief's nav/state (attitude and its covariance),
// and the detector/tracker's pixel, mapped to Az/El with its covariance, is published
// (sim::CameraChain, the same chain as `coopnav sim --fidelity full`). Association as in a
// live run: a deputy is searched for only where a baseline places it, so a LOS is published for
// a deputy epoch only after its baseline (and a nav/state) has arrived. --los measurement keeps
// the measurement-level LOS (az/el drawn from truth with the scenario's camera errors).
#include <cmath>
#include <cstdio>
#include <exception>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/sim/camera_chain.hpp"
#include "coopnav/vision/frame_source.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

struct BaselineSample {
  Eigen::Vector3d r_sd_ned_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Identity();
};

struct Attitude {
  std::int64_t t_gps_ns = 0;
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d P_att_rad2 = Eigen::Matrix3d::Identity();
};

v1::TrackState to_proto(vision::TrackState s) {
  switch (s) {
    case vision::TrackState::tracking: return v1::TRACK_STATE_TRACKED;
    case vision::TrackState::reacquired: return v1::TRACK_STATE_REACQUIRED;
    case vision::TrackState::coasting: return v1::TRACK_STATE_COASTING;
    case vision::TrackState::lost: return v1::TRACK_STATE_LOST;
  }
  return v1::TRACK_STATE_UNSPECIFIED;
}

// The attitude block of nav/state's covariance (diagonal, labelled rho_n rho_e rho_d).
std::optional<Attitude> attitude_of(const v1::NavState& n) {
  Attitude a;
  a.t_gps_ns = n.header().t_gps_ns();
  a.q_nb = Eigen::Quaterniond(n.q_nb().w(), n.q_nb().x(), n.q_nb().y(), n.q_nb().z());
  if (!(std::abs(a.q_nb.norm() - 1.0) < 1e-3)) return std::nullopt;
  a.q_nb.normalize();
  a.P_att_rad2.setZero();
  int found = 0;
  const auto& cov = n.error_covariance();
  for (int i = 0; i < n.error_state_labels_size(); ++i) {
    const std::string& l = n.error_state_labels(i);
    const int k = l == "rho_n" ? 0 : l == "rho_e" ? 1 : l == "rho_d" ? 2 : -1;
    if (k < 0) continue;
    const int idx = cov.cols() > 1 ? i * static_cast<int>(cov.cols()) + i : i;  // diagonal, or a full matrix
    if (idx >= cov.values_size()) return std::nullopt;
    const double v = cov.values(idx);
    if (!std::isfinite(v) || v <= 0.0) return std::nullopt;
    a.P_att_rad2(k, k) = v;
    ++found;
  }
  if (found != 3) return std::nullopt;
  return a;
}

struct FrameOptions {
  std::string frames = "render";   // render | images:DIR | video:FILE | camera:N
  std::string record_dir;          // render: write each frame + frames.csv here
  std::int64_t video_start_gps_ns = -1;  // video: stamp of its first frame (-1: scenario start)
  double fps = 1.0;                // video without container times, images without stamps
};

// One line of an image folder's frames.csv: file,t_gps_ns,deputy,head_az_rad,head_el_rad.
struct SidecarEntry {
  std::int64_t t_gps_ns = 0;
  std::string deputy;
  Eigen::Vector2d head_azel_rad = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> truth_pixel_px;  // optional columns 6-7 (recorded rendered frames)
};

// The frame sidecar (an image folder's frames.csv, keyed by file name; a video's FILE.csv, keyed by
// frame index from 0); malformed lines are counted, not used. No sidecar: an empty map.
std::map<std::string, SidecarEntry> read_sidecar(const std::filesystem::path& csv, std::uint64_t& bad_lines) {
  std::map<std::string, SidecarEntry> out;
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string file, t, deputy, az, el, tu, tv;
    if (!std::getline(ss, file, ',') || !std::getline(ss, t, ',') || !std::getline(ss, deputy, ',') ||
        !std::getline(ss, az, ',') || !std::getline(ss, el, ',')) {
      ++bad_lines;
      continue;
    }
    try {
      SidecarEntry e;
      std::size_t used = 0;
      e.t_gps_ns = std::stoll(t, &used);
      if (used != t.size()) throw std::invalid_argument(t);
      e.deputy = deputy;
      e.head_azel_rad = {std::stod(az), std::stod(el)};
      if (!e.head_azel_rad.allFinite()) throw std::invalid_argument(az);
      if (std::getline(ss, tu, ',') && std::getline(ss, tv)) e.truth_pixel_px = Eigen::Vector2d(std::stod(tu), std::stod(tv));
      out[file] = e;
    } catch (const std::exception&) {
      ++bad_lines;
    }
  }
  return out;
}

// How fast the chief's attitude may change between nav/states (the paper's attitude sinusoids
// reach 0.18 deg/s): it widens the search window when nav/state is late or the estimator is
// down, so that the camera keeps measuring from the last attitude.
constexpr double kAttitudeRateBound_radps = 0.5 * std::numbers::pi / 180.0;

// The attitude at t_ns: slerp between the nav/states bracketing it, else the nearest one,
// with its covariance grown by the attitude-rate bound over the time it is extrapolated.
std::optional<Attitude> attitude_at(const std::map<std::int64_t, Attitude>& attitudes, std::int64_t t_ns) {
  if (attitudes.empty()) return std::nullopt;
  const auto hi = attitudes.lower_bound(t_ns);
  if (hi == attitudes.end()) {
    Attitude a = std::prev(hi)->second;
    const double age_s = static_cast<double>(t_ns - a.t_gps_ns) * 1e-9;
    const double grown_rad = kAttitudeRateBound_radps * age_s;
    a.P_att_rad2.diagonal().array() += grown_rad * grown_rad;
    return a;
  }
  if (hi == attitudes.begin() || hi->first == t_ns) return hi->second;
  const Attitude& a = std::prev(hi)->second;
  const Attitude& b = hi->second;
  const double f = static_cast<double>(t_ns - a.t_gps_ns) / static_cast<double>(b.t_gps_ns - a.t_gps_ns);
  Attitude r;
  r.t_gps_ns = t_ns;
  r.q_nb = a.q_nb.slerp(f, b.q_nb).normalized();
  r.P_att_rad2 = a.P_att_rad2.cwiseMax(b.P_att_rad2);
  return r;
}

int run_vision(const swarm::ServiceOptions& opt, double association_wait_s, const std::string& los_mode,
               const FrameOptions& fo) {
  swarm::install_stop_handlers();
  const swarm::SimContext ctx = swarm::load_sim(opt, true);
  if (ctx.scenario.chief().id != opt.vehicle) {
    std::fprintf(stderr, "vision: the camera is on the chief '%s', not on '%s'\n", ctx.scenario.chief().id.c_str(),
                 opt.vehicle.c_str());
    return 2;
  }
  const bool camera_mode = los_mode == "camera";
  // The frame source: the renderer (inside the camera chain) or real pixels.
  std::unique_ptr<vision::FrameSource> source;
  std::map<std::string, SidecarEntry> sidecar;
  std::uint64_t bad_sidecar_lines = 0;
  const std::int64_t t0_gps_ns = ctx.gps_ns_at(0.0);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / fo.fps));
  if (fo.frames != "render") {
    if (!camera_mode) {
      std::fprintf(stderr, "vision: --frames %s needs --los camera\n", fo.frames.c_str());
      return 2;
    }
    const auto colon = fo.frames.find(':');
    const std::string kind = fo.frames.substr(0, colon), arg = colon == std::string::npos ? "" : fo.frames.substr(colon + 1);
    if (kind == "images" && !arg.empty()) {
      source = vision::make_image_folder_source(arg, t0_gps_ns, period_ns);
      sidecar = read_sidecar(std::filesystem::path(arg) / "frames.csv", bad_sidecar_lines);
    } else if (kind == "video" && !arg.empty()) {
      source = vision::make_video_source(arg, fo.video_start_gps_ns >= 0 ? fo.video_start_gps_ns : t0_gps_ns, period_ns);
      sidecar = read_sidecar(arg + ".csv", bad_sidecar_lines);
    } else if (kind == "camera" && !arg.empty() && arg.find_first_not_of("0123456789") == std::string::npos &&
               arg.size() < 4) {
      source = vision::make_camera_source(std::stoi(arg), [&ctx] { return ctx.gps_ns_at(ctx.now_s()); });
    } else {
      std::fprintf(stderr, "vision: --frames '%s': expected render, images:DIR, video:FILE or camera:N\n", fo.frames.c_str());
      return 2;
    }
    if (!source->error().empty() && source->error() != "end of stream") {
      std::fprintf(stderr, "vision: --frames %s: %s\n", fo.frames.c_str(), source->error().c_str());
      return 2;
    }
  }
  std::ofstream record_index;
  if (!fo.record_dir.empty() && (source || !camera_mode)) {
    std::fprintf(stderr, "vision: --record needs --frames render and --los camera\n");
    return 2;
  }
  if (!fo.record_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(fo.record_dir, ec);
    record_index.open(std::filesystem::path(fo.record_dir) / "frames.csv");
    if (ec || !record_index) {
      std::fprintf(stderr, "vision: --record %s: cannot create the folder or its frames.csv\n", fo.record_dir.c_str());
      return 2;
    }
    record_index << "# file,t_gps_ns,deputy,head_az_rad,head_el_rad,true_u_px,true_v_px\n";
  }
  bus::Bus bus(swarm::bus_options(opt, ctx.clock, opt.vehicle));
  bus::Publisher<v1::VisionLos> los_pub(bus, bus::topic::vision_los);
  std::mutex mutex;
  std::map<std::pair<std::string, std::int64_t>, BaselineSample> baselines;  // (deputy, epoch)
  // nav/state attitudes by their epoch: the search window is predicted from the attitude at the
  // frame's epoch (interpolated), not from the newest one, which runs association_wait_s (and
  // any processing lag) ahead of the frame while the chief pitches and rolls.
  std::map<std::int64_t, Attitude> attitudes;
  std::uint64_t bad_nav_states = 0;
  bus::Subscription<v1::CdgnssBaseline> baseline_sub(
      bus, bus::topic::cdgnss_baseline, [&](const v1::CdgnssBaseline& b, const bus::SampleMeta& meta) {
        if (meta.vehicle != opt.vehicle) return;  // our own chief only
        BaselineSample s;
        s.r_sd_ned_m = {b.r_sd_ned_m().x(), b.r_sd_ned_m().y(), b.r_sd_ned_m().z()};
        const auto& u = b.r_sd_cov_ned_m2().upper();
        if (u.size() == 6) s.cov_m2 << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
        std::lock_guard lock(mutex);
        baselines[{b.deputy(), b.header().t_gps_ns()}] = s;
      });
  bus::Subscription<v1::NavState> nav_sub(bus, bus::topic::nav_state, [&](const v1::NavState& n, const bus::SampleMeta& meta) {
    if (meta.vehicle != opt.vehicle) return;
    const auto a = attitude_of(n);
    std::lock_guard lock(mutex);
    if (!a) {
      ++bad_nav_states;
      return;
    }
    attitudes[a->t_gps_ns] = *a;
    while (attitudes.size() > 2 && attitudes.begin()->first < attitudes.rbegin()->first - 20'000'000'000) attitudes.erase(attitudes.begin());
  });
  const std::string los_from = !camera_mode ? "measurement level"
                               : source    ? "frames " + fo.frames + " (detector)"
                                           : "rendered frames (detector)";
  std::printf("vision: %s camera on %s domain %d, clock %s, LOS from %s\n", opt.vehicle.c_str(), opt.dds.c_str(),
              opt.domain, ctx.clock.spec().c_str(), los_from.c_str());
  std::fflush(stdout);

  sim::CameraChain chain(ctx.scenario, ctx.seed);
  const auto& coop = ctx.streams.cooperative;
  std::size_t i = 0;
  const double t_start = std::max(0.0, ctx.now_s());
  while (i < coop.size() && coop[i].t_s < t_start) ++i;
  std::map<std::string, std::uint64_t> published, unassociated, missed, no_attitude, miss_reasons;
  std::uint64_t frame = 0, frames_read = 0, bad_frames = 0, recorded = 0;
  std::string last_bad_frame;
  double sum_sq_truth_err_px2 = 0.0;
  std::uint64_t with_truth = 0;
  v1::VisionLos m;
  // The detection in chain.last() -> m's camera fields.
  const auto fill_camera = [&] {
    const sim::CameraObservation& o = chain.last();
    m.mutable_header()->set_source("camera");
    m.set_pixel_u_px(o.pixel_px.x());
    m.set_pixel_v_px(o.pixel_px.y());
    m.mutable_pixel_cov_px2()->add_upper(o.cov_px2(0, 0));
    m.mutable_pixel_cov_px2()->add_upper(o.cov_px2(0, 1));
    m.mutable_pixel_cov_px2()->add_upper(o.cov_px2(1, 1));
    m.set_score(o.score);
    m.set_track_state(to_proto(o.state));
    m.set_blob_size_px(o.size_px);
    m.set_frame_index(static_cast<std::uint64_t>(o.frame_index));
  };
  const auto publish = [&](const sim::CooperativeMeasurement& c, std::int64_t t_ns) {
    m.mutable_header()->set_t_gps_ns(t_ns);
    m.set_deputy(c.deputy_id);
    m.set_camera("cam0");
    const double u1 = std::cos(c.el_rad) * std::cos(c.az_rad), u2 = std::cos(c.el_rad) * std::sin(c.az_rad),
                 u3 = -std::sin(c.el_rad);  // eq. (9) inverted
    m.mutable_u_los_c()->set_x(u1);
    m.mutable_u_los_c()->set_y(u2);
    m.mutable_u_los_c()->set_z(u3);
    m.set_azimuth_rad(c.az_rad);
    m.set_elevation_rad(c.el_rad);
    m.mutable_azel_cov_rad2()->add_upper(c.cov_azel_rad2(0, 0));
    m.mutable_azel_cov_rad2()->add_upper(c.cov_azel_rad2(0, 1));
    m.mutable_azel_cov_rad2()->add_upper(c.cov_azel_rad2(1, 1));
    if (los_pub.publish(m, c.deputy_id) == bus::PublishResult::ok) ++published[c.deputy_id];
  };
  // Real frames: each frame is searched, when its stamp is association_wait behind the clock, for
  // the deputy its frames.csv names (image folders) or every deputy (a body-fixed camera: head at
  // the boresight), where that deputy's nearest baseline (within 0.5 s) and nav/state put it.
  std::optional<vision::Frame> pending;
  bool source_done = false;
  while (source && !swarm::stop_requested() && !source_done) {
    if (!pending) {
      pending = source->next();
      if (!pending) {
        source_done = true;
        break;
      }
      ++frames_read;
    }
    std::int64_t t_ns = pending->t_gps_ns;
    std::vector<std::string> deputies;
    Eigen::Vector2d head = Eigen::Vector2d::Zero();
    std::optional<Eigen::Vector2d> truth_px;
    const std::string sidecar_key = pending->name.empty() ? std::to_string(pending->index) : pending->name;
    if (const auto it = sidecar.find(sidecar_key); !sidecar.empty() && it != sidecar.end()) {
      t_ns = it->second.t_gps_ns;
      deputies.push_back(it->second.deputy);
      head = it->second.head_azel_rad;
      truth_px = it->second.truth_pixel_px;
    } else {
      for (const sim::VehicleSpec* d : ctx.scenario.deputies()) deputies.push_back(d->id);
    }
    const int view_px = chain.view_size_px();
    if (pending->image.width != view_px || pending->image.height != view_px || !pending->image.consistent()) {
      ++bad_frames;  // wrong size or type: counted, skipped
      last_bad_frame = (pending->name.empty() ? "frame " + std::to_string(pending->index) : pending->name) + ": frame is " +
                       std::to_string(pending->image.width) + "x" + std::to_string(pending->image.height) + ", the camera " +
                       std::to_string(view_px) + "x" + std::to_string(view_px);
      pending.reset();
      continue;
    }
    const double t_s = static_cast<double>(t_ns - t0_gps_ns) * 1e-9;
    const double now = ctx.now_s();
    if (t_s > ctx.scenario.duration_s + 1.0) break;  // past the run
    if (t_s < t_start) {
      pending.reset();
      continue;
    }
    if (now < t_s + association_wait_s) {
      swarm::nap_ms(5);
      continue;
    }
    for (const std::string& deputy : deputies) {
      sim::CooperativeMeasurement c;
      c.deputy_id = deputy;
      c.t_s = t_s;
      std::optional<BaselineSample> baseline;
      std::optional<Attitude> att;
      {
        std::lock_guard lock(mutex);
        std::int64_t best_dt = 500'000'001;
        for (auto it = baselines.lower_bound({deputy, t_ns - 500'000'000});
             it != baselines.end() && it->first.first == deputy && it->first.second <= t_ns + 500'000'000; ++it) {
          const std::int64_t dt = std::abs(it->first.second - t_ns);
          if (dt < best_dt) best_dt = dt, baseline = it->second;
        }
        att = attitude_at(attitudes, t_ns);
        std::erase_if(baselines, [&](const auto& k) { return k.first.second < t_ns - 10'000'000'000; });
      }
      if (!baseline) {
        ++unassociated[deputy];
        continue;
      }
      if (!att) {
        ++no_attitude[deputy];
        continue;
      }
      c.r_sd_ned_m = baseline->r_sd_ned_m;
      c.cov_r_sd_ned_m2 = baseline->cov_m2;
      if (!chain.measure_frame(c, att->q_nb, att->P_att_rad2, pending->image, t_ns, head)) {
        const std::string& why = chain.last().reason;
        if (why.rfind("frame is", 0) == 0 || why.rfind("unsupported pixel", 0) == 0 || why.rfind("empty or", 0) == 0) {
          ++bad_frames;  // wrong size or type: the frame, not the deputy
          last_bad_frame = (pending->name.empty() ? "frame " + std::to_string(pending->index) : pending->name) + ": " + why;
          break;
        }
        ++missed[deputy];
        ++miss_reasons[why];
        continue;
      }
      if (truth_px) {
        sum_sq_truth_err_px2 += (chain.last().pixel_px - *truth_px).squaredNorm();
        ++with_truth;
      }
      m.Clear();
      fill_camera();
      publish(c, t_ns);
    }
    pending.reset();
  }
  while (!source && !swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s + association_wait_s + 0.5) break;
    for (; i < coop.size() && coop[i].t_s <= now - association_wait_s; ++i) {
      sim::CooperativeMeasurement c = coop[i];
      const std::int64_t t_ns = ctx.gps_ns_at(c.t_s);
      std::optional<BaselineSample> baseline;
      std::optional<Attitude> att;
      {
        std::lock_guard lock(mutex);
        for (auto it = baselines.lower_bound({c.deputy_id, t_ns - 1'000'000});
             it != baselines.end() && it->first.first == c.deputy_id && it->first.second <= t_ns + 1'000'000; ++it) {
          baseline = it->second;
        }
        att = attitude_at(attitudes, t_ns);
        // Forget epochs well behind the ones still to come.
        std::erase_if(baselines, [&](const auto& k) { return k.first.second < t_ns - 10'000'000'000; });
      }
      if (!baseline) {
        ++unassociated[c.deputy_id];
        continue;
      }
      m.Clear();
      if (camera_mode) {
        if (!att) {
          ++no_attitude[c.deputy_id];
          continue;
        }
        c.r_sd_ned_m = baseline->r_sd_ned_m;
        c.cov_r_sd_ned_m2 = baseline->cov_m2;
        if (!chain.measure(c, att->q_nb, att->P_att_rad2)) {
          ++missed[c.deputy_id];
          ++miss_reasons[chain.last().reason];
          continue;
        }
        fill_camera();
        if (record_index.is_open()) {
          const std::string file = std::to_string(t_ns) + "_" + c.deputy_id + ".png";
          std::string err;
          if (vision::write_image((std::filesystem::path(fo.record_dir) / file).string(), chain.last_image(), &err)) {
            const Eigen::Vector2d& h = chain.last_head_azel_rad();
            const Eigen::Vector2d tp = chain.last().truth_pixel_px.value_or(Eigen::Vector2d::Zero());
            char line[200];
            std::snprintf(line, sizeof line, ",%lld,%s,%.12f,%.12f,%.4f,%.4f\n", static_cast<long long>(t_ns),
                          c.deputy_id.c_str(), h.x(), h.y(), tp.x(), tp.y());
            record_index << file << line << std::flush;
            ++recorded;
          } else {
            std::fprintf(stderr, "vision: --record: %s\n", err.c_str());
          }
        }
      } else {
        m.mutable_header()->set_source("sim-camera");
        m.set_score(1.0);
        m.set_track_state(v1::TRACK_STATE_TRACKED);
        m.set_frame_index(++frame);
      }
      publish(c, t_ns);
    }
    swarm::nap_ms(5);
  }
  std::printf("vision: %s done:", opt.vehicle.c_str());
  for (const auto& [id, n] : published) std::printf(" %s %llu LOS", id.c_str(), static_cast<unsigned long long>(n));
  for (const auto& [id, n] : unassociated)
    std::printf(" (%s %llu epochs without a baseline)", id.c_str(), static_cast<unsigned long long>(n));
  for (const auto& [id, n] : no_attitude)
    std::printf(" (%s %llu epochs before the first nav/state)", id.c_str(), static_cast<unsigned long long>(n));
  for (const auto& [id, n] : missed)
    std::printf(" (%s %llu frames without a detection)", id.c_str(), static_cast<unsigned long long>(n));
  if (source) {
    // Real frames: no truth, so no pixel error; what the source and the tracker rejected.
    std::printf("; camera: %llu frames, %llu detected; frames %s: %llu read, %llu bad%s%s, source: %s",
                static_cast<unsigned long long>(chain.stats().frames), static_cast<unsigned long long>(chain.stats().measured),
                fo.frames.c_str(), static_cast<unsigned long long>(frames_read), static_cast<unsigned long long>(bad_frames),
                last_bad_frame.empty() ? "" : " (last ", last_bad_frame.empty() ? "" : (last_bad_frame + ")").c_str(),
                source_done ? source->error().c_str() : "stopped before its end");
    if (with_truth > 0)
      std::printf(", pixel error RMS %.3f px against frames.csv truth (%llu)",
                  std::sqrt(sum_sq_truth_err_px2 / static_cast<double>(with_truth)), static_cast<unsigned long long>(with_truth));
    if (bad_sidecar_lines > 0) std::printf(", %llu malformed frames.csv lines", static_cast<unsigned long long>(bad_sidecar_lines));
  } else if (camera_mode) {
    if (recorded > 0) std::printf("; recorded %llu frames in %s", static_cast<unsigned long long>(recorded), fo.record_dir.c_str());
    const sim::CameraChainStats& st = chain.stats();
    std::printf("; camera: %llu frames, %llu detected, pixel error RMS %.3f px", static_cast<unsigned long long>(st.frames),
                static_cast<unsigned long long>(st.measured),
                st.measured > 0 ? std::sqrt(st.sum_sq_pixel_err_px2 / static_cast<double>(st.measured)) : 0.0);
  }
  for (const auto& [why, n] : miss_reasons) std::printf("; missed %llu: %s", static_cast<unsigned long long>(n), why.c_str());
  if (bad_nav_states > 0) std::printf("; %llu nav/state without a usable attitude", static_cast<unsigned long long>(bad_nav_states));
  std::printf("\n");
  return 0;
}

}  // namespace

void add_vision_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<swarm::ServiceOptions>();
  auto wait = std::make_shared<double>(0.8);
  auto los = std::make_shared<std::string>("camera");
  auto fo = std::make_shared<FrameOptions>();
  CLI::App* cmd = app.add_subcommand("vision", "chief camera LOS per deputy (simulated: rendered frames through the detector) -> vision/los");
  swarm::add_service_options(*cmd, *opt);
  cmd->add_option("--association-wait", *wait, "simulated seconds to wait for a deputy's baseline")->check(CLI::Range(0.0, 5.0));
  cmd->add_option("--los", *los,
                  "camera (rendered frames, search windows from cdgnss/baseline and nav/state, detector and tracker) | "
                  "measurement (az/el drawn from truth with the scenario's camera errors)")
      ->check(CLI::IsMember({"camera", "measurement"}));
  cmd->add_option("--frames", fo->frames,
                  "where --los camera takes its frames: render (the chief's view rendered from the scenario) | "
                  "images:DIR (image folder in name order; stamps and head pointing from DIR/frames.csv "
                  "'file,t_gps_ns,deputy,head_az_rad,head_el_rad[,true_u_px,true_v_px]', else the file name as GPS ns, else scenario start + "
                  "index / --fps) | video:FILE (stamps --video-start-gps-ns + container time, or index / --fps; an optional "
                  "FILE.csv in the frames.csv format, keyed by frame index from 0, gives stamps and head pointing) | "
                  "camera:N (V4L2 device N, stamped by --clock at the grab)")
      ->capture_default_str();
  cmd->add_option("--record", fo->record_dir,
                  "with --frames render: write every rendered frame to DIR as T_DEPUTY.png plus DIR/frames.csv "
                  "(replayable with --frames images:DIR)");
  cmd->add_option("--video-start-gps-ns", fo->video_start_gps_ns, "GPS ns of a video's first frame (default: scenario start)");
  cmd->add_option("--fps", fo->fps, "frame rate for stamps a video or image folder does not carry")
      ->check(CLI::Range(0.001, 10000.0))
      ->capture_default_str();
  cmd->callback([&registry, opt, wait, los, fo] {
    registry.action = [opt, wait, los, fo] {
      try {
        return run_vision(*opt, *wait, *los, *fo);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "vision: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
