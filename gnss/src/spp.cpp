#include "coopnav/gnss/spp.hpp"

#include <array>
#include <cmath>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "navigation_data_impl.hpp"
#include "observation_checks.hpp"
#include "rtklib_convert.hpp"
#include "spp_internal.hpp"

namespace coopnav::gnss {
namespace rtk {

prcopt_t spp_options(const SppOptions& options) {
  prcopt_t opt = prcopt_default;
  opt.mode = PMODE_SINGLE;
  opt.navsys = (options.gps ? SYS_GPS : 0) | (options.glonass ? SYS_GLO : 0) |
               (options.galileo ? SYS_GAL : 0) | (options.beidou ? SYS_CMP : 0) |
               (options.qzss ? SYS_QZS : 0);
  opt.elmin = options.elevation_mask_deg * core::kDeg_rad;
  opt.ionoopt = IONOOPT_BRDC;  // Klobuchar from the broadcast message
  opt.tropopt = TROPOPT_SAAS;  // Saastamoinen with standard atmosphere
  return opt;
}

std::optional<SppFix> spp_from_obsd(const obsd_t* obs, int n, const nav_t& nav, const prcopt_t& opt) {
  sol_t sol{};
  char msg[128] = "";
  if (n <= 0 || !pntpos(obs, n, &nav, &opt, &sol, nullptr, nullptr, msg) || sol.stat == SOLQ_NONE) {
    return std::nullopt;
  }
  SppFix fix;
  fix.t_gps_ns = from_gtime(sol.time);
  fix.r_ecef_m = Eigen::Vector3d(sol.rr[0], sol.rr[1], sol.rr[2]);
  fix.v_ecef_mps = Eigen::Vector3d(sol.rr[3], sol.rr[4], sol.rr[5]);
  double pos[3];
  ecef2pos(sol.rr, pos);
  fix.lat_rad = pos[0];
  fix.lon_rad = pos[1];
  fix.height_m = pos[2];
  // sol.qr holds xx, yy, zz, xy, yz, zx
  fix.cov_ecef_m2 << sol.qr[0], sol.qr[3], sol.qr[5], sol.qr[3], sol.qr[1], sol.qr[4], sol.qr[5], sol.qr[4],
      sol.qr[2];
  fix.receiver_clock_bias_m = sol.dtr[0] * core::earth::kSpeedOfLight_mps;
  fix.satellites_used = sol.ns;
  return fix;
}

}  // namespace rtk

std::optional<SppFix> solve_spp(const ObservationEpoch& epoch, const NavigationData& nav,
                                const SppOptions& options) {
  std::array<obsd_t, MAXOBS> obs;
  int n = rtk::to_obsd_epoch(epoch, obs.data(), MAXOBS);
  std::uint64_t rejected = 0;
  n = rtk::screen_epoch(obs.data(), n, &rejected);
  return rtk::spp_from_obsd(obs.data(), n, nav.impl().nav, rtk::spp_options(options));
}

}  // namespace coopnav::gnss
