// coopnav cdgnss: the CDGNSS engine on recorded RINEX files (chief = base, deputy = rover).
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "coopnav/gnss/cdgnss_rinex.hpp"

namespace coopnav::cli {
namespace {

struct Stats {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d sd = Eigen::Vector3d::Zero();
  int n = 0;
};

Stats stats_of(const std::vector<gnss::CdgnssBaseline>& baselines, gnss::FixStatus status) {
  Stats s;
  for (const auto& b : baselines) {
    if (b.status != status) continue;
    s.mean += b.r_sd_ned_m;
    ++s.n;
  }
  if (s.n == 0) return s;
  s.mean /= s.n;
  for (const auto& b : baselines) {
    if (b.status == status) s.sd += (b.r_sd_ned_m - s.mean).cwiseAbs2();
  }
  s.sd = (s.sd / s.n).cwiseSqrt();
  return s;
}

int write_csv(const std::string& path, const std::vector<gnss::CdgnssBaseline>& baselines) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "cdgnss: cannot write '%s'\n", path.c_str());
    return 2;
  }
  std::fprintf(
      f,
      "t_gps_ns,gps_week,gps_tow_s,r_sd_n_m,r_sd_e_m,r_sd_d_m,cov_nn_m2,cov_ne_m2,cov_nd_m2,cov_ee_m2,"
      "cov_ed_m2,cov_dd_m2,status,ratio,satellites,age_s\n");
  for (const auto& b : baselines) {
    const auto& r = b.r_sd_ned_m;
    const auto& c = b.cov_r_sd_ned_m2;
    std::fprintf(f, "%lld,%d,%.3f,%.4f,%.4f,%.4f,%.4e,%.4e,%.4e,%.4e,%.4e,%.4e,%s,%.1f,%d,%.3f\n",
                 static_cast<long long>(b.t_gps_ns), gnss::gps_week(b.t_gps_ns), gnss::gps_tow_s(b.t_gps_ns),
                 r.x(), r.y(), r.z(), c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2),
                 gnss::to_string(b.status), b.ratio, b.satellites, b.age_s);
  }
  return std::fclose(f) == 0 ? 0 : 2;
}

}  // namespace

void add_cdgnss_command(CLI::App& app, Registry& registry) {
  struct Options {
    std::string base, rover, out, mode = "moving-base", ar = "continuous";
    std::vector<std::string> nav;
    gnss::CdgnssOptions engine;
    bool fnav = false, clamp_sisa = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("cdgnss", "carrier-phase differential baseline from RINEX files (RTKLIB)");
  cmd->add_option("--base", opt->base, "chief / base RINEX observation file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--rover", opt->rover, "deputy / rover RINEX observation file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--nav", opt->nav, "RINEX navigation file (repeat for GPS + Galileo files)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--mode", opt->mode, "moving-base (default), kinematic or static")
      ->check(CLI::IsMember({"moving-base", "kinematic", "static"}));
  cmd->add_option("--out", opt->out, "CSV file, one line per epoch");
  cmd->add_option("--frequencies", opt->engine.frequencies, "1 (L1/E1) or 2 (L1+L2, default)")
      ->check(CLI::Range(1, 2));
  cmd->add_option("--elevation-mask-deg", opt->engine.elevation_mask_deg, "elevation mask (default 15)")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_option("--ar-mode", opt->ar,
                  "ambiguity resolution: continuous (default), instantaneous, fix-and-hold, off")
      ->check(CLI::IsMember({"continuous", "instantaneous", "fix-and-hold", "off"}));
  cmd->add_option("--ratio", opt->engine.ratio_threshold, "ratio-test threshold (default 3)")
      ->check(CLI::Range(1.0, 100.0));
  cmd->add_flag("!--no-galileo", opt->engine.galileo, "use GPS only");
  cmd->add_flag("--galileo-fnav", opt->fnav,
                "use Galileo F/NAV ephemerides (RTKLIB takes I/NAV only by default)");
  cmd->add_flag("--clamp-galileo-sisa", opt->clamp_sisa,
                "treat Galileo SISA values beyond 6 m as 6 m instead of dropping the satellite");
  cmd->callback([opt, &registry] {
    registry.action = [opt] {
      gnss::CdgnssOptions o = opt->engine;
      o.mode = opt->mode == "kinematic" ? gnss::CdgnssMode::kinematic
               : opt->mode == "static"  ? gnss::CdgnssMode::static_base
                                        : gnss::CdgnssMode::moving_base;
      o.ambiguity_mode = opt->ar == "instantaneous"  ? gnss::AmbiguityMode::instantaneous
                         : opt->ar == "fix-and-hold" ? gnss::AmbiguityMode::fix_and_hold
                         : opt->ar == "off"          ? gnss::AmbiguityMode::off
                                                     : gnss::AmbiguityMode::continuous;
      gnss::CdgnssRinexRun run;
      try {
        if (opt->fnav) gnss::select_galileo_message(gnss::GalileoMessage::fnav);
        run = gnss::run_cdgnss_rinex(opt->base, opt->rover, opt->nav, o,
                                     {.clamp_galileo_accuracy = opt->clamp_sisa});
      } catch (const std::exception& e) {
        std::fprintf(stderr, "cdgnss: %s\n", e.what());
        return 2;
      }
      const auto& h = run.health;
      std::printf(
          "cdgnss: %s, %zu chief and %zu deputy epochs, %zu solutions (%llu fixed, %llu float, %llu "
          "failed)\n",
          opt->mode.c_str(), run.chief_epochs, run.deputy_epochs, run.baselines.size(),
          static_cast<unsigned long long>(h.epochs_fixed), static_cast<unsigned long long>(h.epochs_float),
          static_cast<unsigned long long>(h.epochs_failed));
      std::printf(
          "cdgnss: fix ratio %.1f %%, unmatched %llu, duplicate %llu, backwards %llu, rejected signals "
          "%llu\n",
          100.0 * h.fix_ratio(), static_cast<unsigned long long>(h.unmatched_epochs),
          static_cast<unsigned long long>(h.duplicate_epochs),
          static_cast<unsigned long long>(h.backwards_epochs),
          static_cast<unsigned long long>(h.rejected_signals + run.chief_health.rejected_signals));
      const Stats fixed = stats_of(run.baselines, gnss::FixStatus::fixed);
      if (fixed.n > 0) {
        std::printf(
            "cdgnss: fixed baseline NED mean [%.4f, %.4f, %.4f] m, sd [%.4f, %.4f, %.4f] m, length %.4f m\n",
            fixed.mean.x(), fixed.mean.y(), fixed.mean.z(), fixed.sd.x(), fixed.sd.y(), fixed.sd.z(),
            fixed.mean.norm());
      }
      if (!opt->out.empty()) {
        if (const int rc = write_csv(opt->out, run.baselines); rc != 0) return rc;
        std::printf("cdgnss: wrote %zu lines to %s\n", run.baselines.size(), opt->out.c_str());
      }
      return run.baselines.empty() ? 1 : 0;
    };
  });
}

}  // namespace coopnav::cli
