// Spirent SimGEN moving-base RTK (INSTINCT test data): a rover flying a rose
// figure 0-100 m around a static base, GPS + Galileo, 601 epochs at 1 Hz. The
// engine's baselines against the simulator's 10 Hz truth, interpolated to the
// solution times, as RMS per NED axis.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "coopnav/core/frames.hpp"
#include "coopnav/gnss/cdgnss_rinex.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

// README.md of the data set: the base antenna, ECEF.
const Eigen::Vector3d kBaseEcefM(4157177.06580187, 671230.476590636, 4774767.03105544);

struct Truth {
  std::vector<GpsTimeNs> t;
  std::vector<Eigen::Vector3d> r_ecef_m;

  std::optional<Eigen::Vector3d> at(GpsTimeNs time) const {
    auto it = std::lower_bound(t.begin(), t.end(), time);
    if (it == t.begin() || it == t.end()) return std::nullopt;
    const std::size_t i = static_cast<std::size_t>(it - t.begin());
    const double w = static_cast<double>(time - t[i - 1]) / static_cast<double>(t[i] - t[i - 1]);
    return (1.0 - w) * r_ecef_m[i - 1] + w * r_ecef_m[i];
  }
};

Truth read_truth(const std::string& path) {
  Truth truth;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: Time,GpsCycle,GpsWeek,GpsToW,Pos ECEF X,Y,Z,...
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) v.push_back(std::stod(field));
    if (v.size() < 7) continue;
    const int week = static_cast<int>(v[1]) * 1024 + static_cast<int>(v[2]);
    truth.t.push_back(gps_time_from_week_tow(week, v[3]));
    truth.r_ecef_m.emplace_back(v[4], v[5], v[6]);
  }
  return truth;
}

// Restores RTKLIB's process-wide Galileo message selection after the test.
struct GalileoSelection {
  GalileoMessage saved = selected_galileo_message();
  explicit GalileoSelection(GalileoMessage m) { select_galileo_message(m); }
  ~GalileoSelection() { select_galileo_message(saved); }
};

void run_against_truth(CdgnssMode mode, const char* label) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "gnss/instinct_spirent_rtk");
  COOPNAV_REQUIRE_DATA(dir, "Spirent RTK data (../shared/data/gnss/instinct_spirent_rtk)");
  const Truth truth = read_truth((*dir / "Rover-dynamic_PVA_Spirent.csv").string());
  ASSERT_GT(truth.t.size(), 5000u);

  // The data set's two RTKLIB b34 pitfalls (SOURCE.txt): F/NAV-only Galileo
  // records and a SISA of 25 m read as "no accuracy".
  const GalileoSelection fnav(GalileoMessage::fnav);
  CdgnssOptions options;
  options.mode = mode;
  options.base_ecef_m = mode == CdgnssMode::moving_base ? Eigen::Vector3d::Zero() : kBaseEcefM;
  const CdgnssRinexRun run = run_cdgnss_rinex(
      (*dir / "Base-static_MO_Spirent.obs.gz").string(), (*dir / "Rover-dynamic_MO_Spirent.obs.gz").string(),
      {(*dir / "RINEX_GN_Spirent.23N").string(), (*dir / "RINEX_EN_Spirent.23L").string()}, options,
      {.clamp_galileo_accuracy = true});
  ASSERT_EQ(run.deputy_epochs, 601u);
  ASSERT_GT(run.baselines.size(), 590u);

  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  double max_range_m = 0.0;
  int compared = 0, fixed = 0, galileo_used = 0;
  for (const CdgnssBaseline& b : run.baselines) {
    fixed += b.status == FixStatus::fixed;
    if (b.status != FixStatus::fixed) continue;
    const auto rover = truth.at(b.t_gps_ns);
    if (!rover) continue;
    const Eigen::Vector3d true_r_sd_ecef = *rover - kBaseEcefM;
    // Rotate the ECEF error with the same rotation that made r_sd_ned_m.
    const Eigen::Vector3d err_ecef = b.r_sd_ecef_m - true_r_sd_ecef;
    // NED axes at the chief.
    const core::Geodetic chief = core::geodetic_from_ecef(b.r_chief_ecef_m);
    const Eigen::Matrix3d C_ne = core::C_ne(chief.lat_rad, chief.lon_rad);
    sum_sq += (C_ne * err_ecef).cwiseAbs2();
    max_range_m = std::max(max_range_m, true_r_sd_ecef.norm());
    ++compared;
    galileo_used += b.satellites > 7;
  }
  ASSERT_GT(compared, 580);
  // The chief's own fix: SPP of its observations in moving base, the given position otherwise.
  double chief_error_m = 0.0;
  for (const CdgnssBaseline& b : run.baselines)
    chief_error_m = std::max(chief_error_m, (b.r_chief_ecef_m - kBaseEcefM).norm());
  std::printf("Spirent %s: chief position error at most %.2f m\n", label, chief_error_m);
  EXPECT_LT(chief_error_m, mode == CdgnssMode::moving_base ? 10.0 : 1e-3);
  const Eigen::Vector3d rms = (sum_sq / compared).cwiseSqrt();
  const double fix_ratio = static_cast<double>(fixed) / static_cast<double>(run.baselines.size());
  std::printf(
      "Spirent %s: %d fixed epochs vs truth, fix ratio %.1f %%, RMS N %.2f E %.2f D %.2f mm, "
      "max range %.1f m, Galileo in %d epochs\n",
      label, compared, 100.0 * fix_ratio, 1e3 * rms.x(), 1e3 * rms.y(), 1e3 * rms.z(), max_range_m,
      galileo_used);
  EXPECT_GT(fix_ratio, 0.99);
  EXPECT_GT(max_range_m, 50.0);           // the rose figure really moves the rover
  EXPECT_GT(galileo_used, compared - 5);  // both pitfalls handled: Galileo satellites used
  for (int axis = 0; axis < 3; ++axis) EXPECT_LT(rms[axis], 0.005) << "axis " << axis;  // millimetres
}

TEST(SpirentRtk, MovingBaseBaselineAgainstTruth) {
  run_against_truth(CdgnssMode::moving_base, "moving-base");
}

TEST(SpirentRtk, KinematicBaselineAgainstTruth) { run_against_truth(CdgnssMode::kinematic, "kinematic"); }

// RTKLIB alone uncompresses a .gz beside the original and deletes it after reading, so parallel
// readers (ctest -j, two services) took the file from each other. Each reader now has its own copy.
TEST(CompressedRinex, ParallelReadersEachReadTheWholeFile) {
  const auto dir = testing::data_file(testing::shared_data_dir(), "gnss/instinct_spirent_rtk");
  COOPNAV_REQUIRE_DATA(dir, "gnss/instinct_spirent_rtk");
  const std::string path = (*dir / "Base-static_MO_Spirent.obs.gz").string();
  const std::size_t epochs = read_rinex_observations(path).epochs.size();
  ASSERT_GE(epochs, 600u);
  // Four processes read it three times each, at once; each exits with its count of bad reads.
  std::vector<pid_t> children;
  for (int i = 0; i < 4; ++i) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int bad = 0;
      for (int k = 0; k < 3; ++k) {
        try {
          bad += read_rinex_observations(path).epochs.size() == epochs ? 0 : 1;
        } catch (const std::exception&) {
          ++bad;
        }
      }
      ::_exit(bad);
    }
    children.push_back(pid);
  }
  int bad_reads = 0;
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    bad_reads += WEXITSTATUS(status);
  }
  EXPECT_EQ(bad_reads, 0);
  EXPECT_FALSE(
      std::filesystem::exists(*dir / "Base-static_MO_Spirent.obs"));  // nothing written beside the data
}

}  // namespace
}  // namespace coopnav::gnss
