// coopnav spp: single point positioning over RINEX files.
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "commands.hpp"
#include "coopnav/core/units.hpp"
#include "coopnav/gnss/spp.hpp"

namespace coopnav::cli {

void add_spp_command(CLI::App& app, Registry& registry) {
  struct Options {
    std::string obs, nav;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("spp", "single point positioning of a RINEX observation file");
  cmd->add_option("--obs", opt->obs, "RINEX observation file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--nav", opt->nav, "RINEX navigation file")->required()->check(CLI::ExistingFile);
  cmd->callback([opt, &registry] {
    registry.action = [opt] {
      try {
        const gnss::SppRun run = gnss::solve_spp_rinex(opt->obs, opt->nav);
        if (run.fixes.empty()) {
          std::printf("spp: %d epochs, no solution\n", run.epochs);
          return 1;
        }
        // Mean position and scatter about it.
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        double sats = 0;
        for (const auto& f : run.fixes) {
          mean += f.r_ecef_m;
          sats += f.satellites_used;
        }
        mean /= static_cast<double>(run.fixes.size());
        double scatter2 = 0;
        for (const auto& f : run.fixes) scatter2 += (f.r_ecef_m - mean).squaredNorm();
        const auto& last = run.fixes.back();
        std::printf("spp: %d epochs, %zu solved, %d failed, %.1f satellites per fix\n", run.epochs,
                    run.fixes.size(), run.epochs_failed, sats / static_cast<double>(run.fixes.size()));
        std::printf("spp: mean ECEF [%.3f, %.3f, %.3f] m, 3D scatter %.2f m RMS\n", mean.x(), mean.y(),
                    mean.z(), std::sqrt(scatter2 / static_cast<double>(run.fixes.size())));
        std::printf("spp: last fix lat %.7f deg lon %.7f deg h %.2f m\n", core::rad_to_deg(last.lat_rad),
                    core::rad_to_deg(last.lon_rad), last.height_m);
        return 0;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "spp: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace coopnav::cli
