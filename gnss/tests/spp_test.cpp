// SPP on real GEONET observations (station 0759, 2005-04-02) against the
// station's surveyed position in the RINEX header.
#include "coopnav/gnss/spp.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

Eigen::Vector3d approx_position(const std::string& obs_path) {
  std::ifstream in(obs_path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("APPROX POSITION XYZ") != std::string::npos) {
      std::istringstream fields(line.substr(0, 60));
      Eigen::Vector3d r;
      fields >> r.x() >> r.y() >> r.z();
      return r;
    }
  }
  return Eigen::Vector3d::Zero();
}

TEST(Spp, GeonetStationWithinMetresOfSurvey) {
  const auto dir = testing::rtklib_test_data_dir();
  const auto obs = testing::data_file(dir, "rinex/07590920.05o");
  const auto nav = testing::data_file(dir, "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(obs, "RTKLIB GEONET observation file");
  COOPNAV_REQUIRE_DATA(nav, "RTKLIB GEONET navigation file");

  const SppRun run = solve_spp_rinex(obs->string(), nav->string());
  ASSERT_GT(run.epochs, 10);
  EXPECT_GE(static_cast<double>(run.fixes.size()), 0.95 * run.epochs);
  const Eigen::Vector3d survey = approx_position(obs->string());
  ASSERT_GT(survey.norm(), 6.3e6);

  double sum_sq = 0;
  for (const SppFix& fix : run.fixes) {
    EXPECT_GE(fix.satellites_used, 4);
    EXPECT_GT(fix.cov_ecef_m2.trace(), 0.0);
    sum_sq += (fix.r_ecef_m - survey).squaredNorm();
  }
  const double rms_3d = std::sqrt(sum_sq / static_cast<double>(run.fixes.size()));
  std::printf("SPP 0759: %zu/%d epochs, 3D RMS %.2f m against the header position\n", run.fixes.size(),
              run.epochs, rms_3d);
  EXPECT_LT(rms_3d, 15.0);  // single-frequency SPP with broadcast ionosphere, 2005 geometry
}

TEST(Spp, UnreadableObservationFileIsAClearError) {
  const auto nav = testing::data_file(testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(nav, "RTKLIB GEONET navigation file");
  EXPECT_THROW(solve_spp_rinex("/nonexistent.obs", nav->string()), std::runtime_error);
  EXPECT_THROW(solve_spp_rinex(nav->string(), nav->string()), std::runtime_error);  // a nav file holds no obs
}

}  // namespace
}  // namespace coopnav::gnss
