// The CDGNSS engine against Debian's rnx2rtkp on the GEONET pair 0759 (chief /
// base) and 3040 (deputy / rover), 3.3 km apart, L1+L2, with the same options
// written to an rnx2rtkp configuration file. Per epoch the baselines agree to
// under 1 mm; rnx2rtkp prints 0.1 mm.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "coopnav/testing/data.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

struct ReferenceEpoch {
  Eigen::Vector3d enu_m;
  Eigen::Vector3d sd_enu_m;    // sde sdn sdu
  Eigen::Vector3d sd_cross_m;  // sden sdnu sdue (signed square roots)
  int q = 0, ns = 0;
  double ratio = 0.0;
};

bool have_rnx2rtkp() { return std::system("command -v rnx2rtkp > /dev/null 2>&1") == 0; }

// Runs rnx2rtkp with the engine's options spelled out as rnx2rtkp keys.
std::map<GpsTimeNs, ReferenceEpoch> run_rnx2rtkp(const CdgnssOptions& o, const std::string& rover,
                                                 const std::string& base, const std::string& nav) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("coopnav_rnx2rtkp_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto conf = dir / "cdgnss.conf";
  const auto pos = dir / "cdgnss.pos";
  {
    std::ofstream c(conf);
    const char* mode = o.mode == CdgnssMode::moving_base ? "movingbase"
                       : o.mode == CdgnssMode::kinematic ? "kinematic"
                                                         : "static";
    const char* ar = o.ambiguity_mode == AmbiguityMode::off             ? "off"
                     : o.ambiguity_mode == AmbiguityMode::continuous    ? "continuous"
                     : o.ambiguity_mode == AmbiguityMode::instantaneous ? "instantaneous"
                                                                        : "fix-and-hold";
    const int navsys =
        (o.gps ? 1 : 0) | (o.glonass ? 4 : 0) | (o.galileo ? 8 : 0) | (o.qzss ? 16 : 0) | (o.beidou ? 32 : 0);
    c << "pos1-posmode=" << mode << "\n"
      << "pos1-frequency=" << (o.frequencies == 1 ? "l1" : "l1+2") << "\n"
      << "pos1-soltype=forward\n"
      << "pos1-elmask=" << o.elevation_mask_deg << "\n"
      << "pos1-navsys=" << navsys << "\n"
      << "pos1-ionoopt=brdc\n"
      << "pos1-tropopt=saas\n"
      << "pos2-armode=" << ar << "\n"
      << "pos2-arthres=" << o.ratio_threshold << "\n"
      << "out-solformat=enu\n"
      << "out-outhead=off\n";
    if (o.mode != CdgnssMode::moving_base) {
      char line[200];
      std::snprintf(line, sizeof line, "ant2-postype=xyz\nant2-pos1=%.4f\nant2-pos2=%.4f\nant2-pos3=%.4f\n",
                    o.base_ecef_m.x(), o.base_ecef_m.y(), o.base_ecef_m.z());
      c << line;
    }
  }
  const std::string cmd = "rnx2rtkp -k '" + conf.string() + "' -o '" + pos.string() + "' '" + rover + "' '" +
                          base + "' '" + nav + "' > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::map<GpsTimeNs, ReferenceEpoch> out;
  std::ifstream in(pos);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::string stamp = line.substr(0, 23);
    for (char& ch : stamp) ch = (ch == '/' || ch == ':') ? ' ' : ch;
    gtime_t t{};
    if (str2time(stamp.c_str(), 0, 23, &t) != 0) continue;
    std::istringstream fields(line.substr(23));
    ReferenceEpoch r;
    double age;
    fields >> r.enu_m.x() >> r.enu_m.y() >> r.enu_m.z() >> r.q >> r.ns >> r.sd_enu_m.x() >> r.sd_enu_m.y() >>
        r.sd_enu_m.z() >> r.sd_cross_m.x() >> r.sd_cross_m.y() >> r.sd_cross_m.z() >> age >> r.ratio;
    if (fields) out[rtk::from_gtime(t)] = r;
  }
  std::filesystem::remove_all(dir);
  return out;
}

struct Geonet {
  std::string base_obs, rover_obs, nav;
};

std::optional<Geonet> geonet() {
  const auto dir = testing::rtklib_test_data_dir();
  const auto b = testing::data_file(dir, "rinex/07590920.05o");
  const auto r = testing::data_file(dir, "rinex/30400920.05o");
  const auto n = testing::data_file(dir, "rinex/07590920.05n");
  if (!b || !r || !n) return std::nullopt;
  return Geonet{b->string(), r->string(), n->string()};
}

void compare_with_rnx2rtkp(CdgnssOptions options, const char* label) {
  const auto data = geonet();
  COOPNAV_REQUIRE_DATA(data, "RTKLIB GEONET pair 0759/3040");
  if (!have_rnx2rtkp()) GTEST_SKIP() << "skipped: rnx2rtkp (Debian package rtklib) not installed";

  const RinexObservations base = read_rinex_observations(data->base_obs, 2);
  const RinexObservations rover = read_rinex_observations(data->rover_obs, 1);
  if (options.mode != CdgnssMode::moving_base) options.base_ecef_m = base.approx_position_ecef_m;
  const NavigationData nav = NavigationData::from_rinex(data->nav);

  std::map<GpsTimeNs, CdgnssBaseline> ours;
  // Keyed by time rounded to the millisecond rnx2rtkp prints.
  CdgnssEngine engine(nav, options, [&](const CdgnssBaseline& b) {
    ours[(b.t_gps_ns + 500'000) / 1'000'000 * 1'000'000] = b;
  });
  ASSERT_TRUE(engine.add_deputy(3040));
  // Interleave as two live streams would: chief then deputy per epoch.
  std::size_t ib = 0;
  for (const ObservationEpoch& r : rover.epochs) {
    while (ib < base.epochs.size() && base.epochs[ib].t_gps_ns <= r.t_gps_ns)
      engine.push_chief(base.epochs[ib++]);
    engine.push_deputy(3040, r);
  }
  while (ib < base.epochs.size()) engine.push_chief(base.epochs[ib++]);
  const auto reference = run_rnx2rtkp(options, data->rover_obs, data->base_obs, data->nav);
  ASSERT_GT(reference.size(), 100u);
  {
    const DeputyHealth* h = engine.health(3040);
    std::printf(
        "%s: base %zu rover %zu epochs; received %llu solved %llu failed %llu unmatched %llu dup %llu back "
        "%llu rejected %llu\n",
        label, base.epochs.size(), rover.epochs.size(), (unsigned long long)h->epochs_received,
        (unsigned long long)h->epochs_solved, (unsigned long long)h->epochs_failed,
        (unsigned long long)h->unmatched_epochs, (unsigned long long)h->duplicate_epochs,
        (unsigned long long)h->backwards_epochs, (unsigned long long)h->rejected_signals);
  }
  for (const auto& [t, b] : ours) {
    if (!reference.count(t)) std::printf("only engine: %lld %s\n", (long long)t, to_string(b.status));
  }
  for (const auto& [t, r] : reference) {
    if (!ours.count(t)) std::printf("only rnx2rtkp: %lld q %d\n", (long long)t, r.q);
  }
  ASSERT_EQ(ours.size(), reference.size());
  double max_diff_m = 0.0, max_sd_diff_m = 0.0;
  int fixed = 0;
  int covariance_checked = 0;
  for (const auto& [t, ref] : reference) {
    auto it = ours.find(t);
    ASSERT_NE(it, ours.end()) << "no engine solution at " << t;
    const CdgnssBaseline& b = it->second;
    const Eigen::Vector3d enu(b.r_sd_ned_m.y(), b.r_sd_ned_m.x(), -b.r_sd_ned_m.z());
    const double diff = (enu - ref.enu_m).cwiseAbs().maxCoeff();
    max_diff_m = std::max(max_diff_m, diff);
    EXPECT_LT(diff, 1e-3) << label << " epoch " << t;
    EXPECT_EQ(static_cast<int>(b.status == FixStatus::fixed               ? 1
                               : b.status == FixStatus::float_ambiguities ? 2
                                                                          : 5),
              ref.q);
    EXPECT_EQ(b.satellites, ref.ns);
    EXPECT_NEAR(b.ratio, ref.ratio, 0.051 + 1e-3 * ref.ratio);
    // Covariance: NED -> ENU against the signed square roots rnx2rtkp prints
    // (0.1 mm steps, so compared in m^2 with that rounding carried through).
    const Eigen::Matrix3d& C = b.cov_r_sd_ned_m2;
    const double ours_enu[6] = {C(1, 1), C(0, 0), C(2, 2), C(1, 0), -C(0, 2), -C(2, 1)};  // ee nn uu en nu ue
    const double printed[6] = {ref.sd_enu_m.x(),   ref.sd_enu_m.y(),   ref.sd_enu_m.z(),
                               ref.sd_cross_m.x(), ref.sd_cross_m.y(), ref.sd_cross_m.z()};
    for (int k = 0; k < 6; ++k) {
      const double s = printed[k];
      const double reference_m2 = s < 0 ? -s * s : s * s;
      // Every epoch: the engine hands rtkpos bit-identical records (time tags included,
      // rtk::to_gtime), so the covariances agree to print rounding over the whole file.
      ++covariance_checked;
      const double tolerance_m2 = 2.0 * std::fabs(s) * 0.5e-4 + 0.26e-8;
      const double diff = std::fabs(ours_enu[k] - reference_m2);
      max_sd_diff_m = std::max(max_sd_diff_m, diff);
      EXPECT_LE(diff, tolerance_m2) << label << " epoch " << t << " covariance element " << k;
    }
    // Symmetric, positive definite.
    EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT(C.determinant(), 0.0);
    fixed += b.status == FixStatus::fixed;
  }
  const double fix_ratio = static_cast<double>(fixed) / static_cast<double>(reference.size());
  const DeputyHealth* h = engine.health(3040);
  ASSERT_NE(h, nullptr);
  std::printf(
      "%s: %zu epochs, max |engine - rnx2rtkp| %.2e m, max covariance difference %.2e m^2, fix ratio %.1f "
      "%%\n",
      label, reference.size(), max_diff_m, max_sd_diff_m, 100.0 * fix_ratio);
  EXPECT_EQ(covariance_checked, 6 * static_cast<int>(reference.size()));
  EXPECT_GT(fix_ratio, 0.95);
  EXPECT_DOUBLE_EQ(h->fix_ratio(), fix_ratio);
  EXPECT_EQ(h->resets, 0u);
  EXPECT_EQ(h->duplicate_epochs + h->backwards_epochs, 0u);
  // 3.3 km baseline to the south-east.
  const Eigen::Vector3d last = ours.rbegin()->second.r_sd_ned_m;
  EXPECT_NEAR(last.head<2>().norm(), 3335.0, 20.0);
}

TEST(CdgnssVsRnx2rtkp, GeonetMovingBase) {
  CdgnssOptions options;
  options.mode = CdgnssMode::moving_base;
  compare_with_rnx2rtkp(options, "moving-base");
}

TEST(CdgnssVsRnx2rtkp, GeonetKinematic) {
  CdgnssOptions options;
  options.mode = CdgnssMode::kinematic;
  compare_with_rnx2rtkp(options, "kinematic");
}

TEST(CdgnssVsRnx2rtkp, GeonetKinematicFixAndHoldL1) {
  CdgnssOptions options;
  options.mode = CdgnssMode::kinematic;
  options.frequencies = 1;
  options.ambiguity_mode = AmbiguityMode::fix_and_hold;
  options.elevation_mask_deg = 10.0;
  compare_with_rnx2rtkp(options, "kinematic L1 fix-and-hold");
}

}  // namespace
}  // namespace coopnav::gnss
