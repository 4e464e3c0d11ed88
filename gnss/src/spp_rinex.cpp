#include <cstdio>
#include <stdexcept>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/spp.hpp"
#include "navigation_data_impl.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

struct ObsFile {
  obs_t obs{};
  ~ObsFile() { freeobs(&obs); }
};

}  // namespace

SppRun solve_spp_rinex(const std::string& obs_path, const std::string& nav_path) {
  NavigationData nav = NavigationData::from_rinex(nav_path);
  ObsFile file;
  if (std::FILE* f = std::fopen(obs_path.c_str(), "r")) {
    std::fclose(f);
  } else {
    throw std::runtime_error("cannot open RINEX observation file '" + obs_path + "'");
  }
  if (readrnx(obs_path.c_str(), 1, "", &file.obs, nullptr, nullptr) <= 0 || file.obs.n <= 0) {
    throw std::runtime_error("'" + obs_path + "' holds no RINEX observations");
  }
  sortobs(&file.obs);

  prcopt_t opt = prcopt_default;
  opt.mode = PMODE_SINGLE;
  opt.navsys = SYS_GPS | SYS_GLO | SYS_GAL | SYS_CMP | SYS_QZS;
  opt.elmin = 10.0 * D2R;  // 10 deg mask: low satellites add multipath more than geometry
  opt.ionoopt = IONOOPT_BRDC;
  opt.tropopt = TROPOPT_SAAS;

  SppRun run;
  const obsd_t* data = file.obs.data;
  const int total = file.obs.n;
  for (int i = 0; i < total;) {
    int n = 1;
    while (i + n < total && timediff(data[i + n].time, data[i].time) < 1e-6) ++n;
    ++run.epochs;
    sol_t sol{};
    char msg[128] = "";
    if (pntpos(data + i, n, &nav.impl().nav, &opt, &sol, nullptr, nullptr, msg) && sol.stat != SOLQ_NONE) {
      SppFix fix;
      fix.t_gps_ns = rtk::from_gtime(sol.time);
      fix.r_ecef_m = Eigen::Vector3d(sol.rr[0], sol.rr[1], sol.rr[2]);
      double pos[3];
      ecef2pos(sol.rr, pos);
      fix.lat_rad = pos[0];
      fix.lon_rad = pos[1];
      fix.height_m = pos[2];
      // sol.qr holds xx, yy, zz, xy, yz, zx
      fix.cov_ecef_m2 << sol.qr[0], sol.qr[3], sol.qr[5], sol.qr[3], sol.qr[1], sol.qr[4], sol.qr[5],
          sol.qr[4], sol.qr[2];
      fix.receiver_clock_bias_m = sol.dtr[0] * CLIGHT;
      fix.satellites_used = sol.ns;
      run.fixes.push_back(fix);
    } else {
      ++run.epochs_failed;
    }
    i += n;
  }
  return run;
}

}  // namespace coopnav::gnss
