// coopnav vision: the chief camera's line of sight to each deputy -> coopnav/vision/los.
// Simulated at measurement level from the scenario (the batch simulator's az/el with the
// camera's white and correlated error). Association as the live service does it: a deputy
// is searched for only where a CDGNSS baseline places it, so a LOS is published for a
// deputy epoch only after its cdgnss/baseline has arrived.
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "commands.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/bus/subscription.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "swarm.hpp"

namespace coopnav::cli {
namespace {

int run_vision(const swarm::ServiceOptions& opt, double association_wait_s) {
  swarm::install_stop_handlers();
  const swarm::SimContext ctx = swarm::load_sim(opt, true);
  if (ctx.scenario.chief().id != opt.vehicle) {
    std::fprintf(stderr, "vision: the camera is on the chief '%s', not on '%s'\n", ctx.scenario.chief().id.c_str(),
                 opt.vehicle.c_str());
    return 2;
  }
  bus::Bus bus(swarm::bus_options(opt, ctx.clock, opt.vehicle));
  bus::Publisher<v1::VisionLos> los_pub(bus, bus::topic::vision_los);
  std::mutex mutex;
  std::set<std::pair<std::string, std::int64_t>> baselines;  // (deputy, epoch) with a baseline
  bus::Subscription<v1::CdgnssBaseline> baseline_sub(bus, bus::topic::cdgnss_baseline,
                                                     [&](const v1::CdgnssBaseline& b, const bus::SampleMeta& meta) {
                                                       if (meta.vehicle != opt.vehicle) return;  // our own chief only
                                                       std::lock_guard lock(mutex);
                                                       baselines.emplace(b.deputy(), b.header().t_gps_ns());
                                                     });
  std::printf("vision: %s camera on %s domain %d, clock %s\n", opt.vehicle.c_str(), opt.dds.c_str(), opt.domain,
              ctx.clock.spec().c_str());
  std::fflush(stdout);

  const auto& coop = ctx.streams.cooperative;
  std::size_t i = 0;
  const double t_start = std::max(0.0, ctx.now_s());
  while (i < coop.size() && coop[i].t_s < t_start) ++i;
  std::map<std::string, std::uint64_t> published, unassociated;
  std::uint64_t frame = 0;
  v1::VisionLos m;
  while (!swarm::stop_requested()) {
    const double now = ctx.now_s();
    if (now > ctx.scenario.duration_s + association_wait_s + 0.5) break;
    for (; i < coop.size() && coop[i].t_s <= now - association_wait_s; ++i) {
      const auto& c = coop[i];
      const std::int64_t t_ns = ctx.gps_ns_at(c.t_s);
      bool associated = false;
      {
        std::lock_guard lock(mutex);
        for (auto it = baselines.lower_bound({c.deputy_id, t_ns - 1'000'000});
             it != baselines.end() && it->first == c.deputy_id && it->second <= t_ns + 1'000'000; ++it) {
          associated = true;
        }
        // Forget epochs well behind the ones still to come.
        std::erase_if(baselines, [&](const auto& k) { return k.second < t_ns - 10'000'000'000; });
      }
      if (!associated) {
        ++unassociated[c.deputy_id];
        continue;
      }
      m.Clear();
      m.mutable_header()->set_t_gps_ns(t_ns);
      m.mutable_header()->set_source("sim-camera");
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
      m.set_score(1.0);
      m.set_track_state(v1::TRACK_STATE_TRACKED);
      m.set_frame_index(++frame);
      if (los_pub.publish(m, c.deputy_id) == bus::PublishResult::ok) ++published[c.deputy_id];
    }
    swarm::nap_ms(5);
  }
  std::printf("vision: %s done:", opt.vehicle.c_str());
  for (const auto& [id, n] : published) std::printf(" %s %llu LOS", id.c_str(), static_cast<unsigned long long>(n));
  for (const auto& [id, n] : unassociated)
    std::printf(" (%s %llu epochs without a baseline)", id.c_str(), static_cast<unsigned long long>(n));
  std::printf("\n");
  return 0;
}

}  // namespace

void add_vision_command(CLI::App& app, Registry& registry) {
  auto opt = std::make_shared<swarm::ServiceOptions>();
  auto wait = std::make_shared<double>(0.8);
  CLI::App* cmd = app.add_subcommand("vision", "chief camera LOS per deputy (simulated, measurement level) -> vision/los");
  swarm::add_service_options(*cmd, *opt);
  cmd->add_option("--association-wait", *wait, "simulated seconds to wait for a deputy's baseline")->check(CLI::Range(0.0, 5.0));
  cmd->callback([&registry, opt, wait] {
    registry.action = [opt, wait] {
      try {
        return run_vision(*opt, *wait);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "vision: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
