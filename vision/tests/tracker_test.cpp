#include "coopnav/vision/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coopnav/core/units.hpp"
#include "coopnav/vision/association.hpp"
#include "coopnav/vision/renderer.hpp"
#include "coopnav/vision/search_window.hpp"
#include "vision_test_support.hpp"

namespace coopnav::vision {
namespace {

using testing::deputy_at;
using testing::window_camera;

// Chief level, nose north (q_nb = identity), camera looking forward: r_sd_ned = C_bc^T r_cd_cv.
DeputyPrediction predict(const CameraModel& cam, int id, const Eigen::Vector3d& r_cd_cv_m) {
  DeputyPrediction p;
  p.deputy_id = id;
  p.r_sd_ned_m = cam.C_bc_cv.transpose() * r_cd_cv_m;
  p.P_r_sd_ned_m2 = Eigen::Matrix3d::Identity() * 0.03 * 0.03;
  p.P_att_rad2 = Eigen::Matrix3d::Identity() * 2e-4 * 2e-4;
  return p;
}

TEST(Association, GlobalNotGreedy) {
  // Row 0 is closest to column 0, but then row 1 has nothing: the global optimum swaps them.
  Eigen::MatrixXd cost(2, 2);
  cost << 1.0, 2.0, 1.5, 1e12;
  const auto a = assign_global(cost, 10.0);
  EXPECT_EQ(a[0], 1);
  EXPECT_EQ(a[1], 0);
  // A row whose only option costs more than a miss stays unassigned.
  Eigen::MatrixXd far(1, 1);
  far << 20.0;
  EXPECT_EQ(assign_global(far, 10.0)[0], -1);
  EXPECT_EQ(assign_global(Eigen::MatrixXd(0, 3), 1.0).size(), 0u);
  EXPECT_EQ(assign_global(Eigen::MatrixXd(2, 0), 1.0), (std::vector<int>{-1, -1}));
}

TEST(SearchWindow, ProjectsBaselineAndGrowsWithUncertainty) {
  const CameraModel cam = window_camera(640, 480);
  const Eigen::Vector3d r_cd = deputy_at(cam, {400.0, 200.0}, 12.0);
  DeputyPrediction p = predict(cam, 1, r_cd);
  const SearchWindow w = predict_search_window(cam, p);
  ASSERT_TRUE(w.ok()) << w.error;
  EXPECT_NEAR((w.predicted_px - Eigen::Vector2d(400.0, 200.0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(w.expected_size_px, 12.0, 1e-6);
  EXPECT_TRUE(w.in_view);
  // 1 mrad of attitude error is 1.9 px at f = 1900 px.
  p.P_att_rad2 = Eigen::Matrix3d::Identity() * 1e-6;
  p.P_r_sd_ned_m2.setZero();
  const SearchWindow w2 = predict_search_window(cam, p);
  EXPECT_NEAR(std::sqrt(w2.cov_px2(0, 0)), 1.9, 0.05);
  p.P_att_rad2 *= 100.0;
  EXPECT_GT(predict_search_window(cam, p).window.width, w2.window.width);
  p.r_sd_ned_m.x() = NAN;
  EXPECT_FALSE(predict_search_window(cam, p).ok());
}

TEST(SearchWindow, CovarianceTooLargeForAnIntGivesTheWholeImage) {
  // GIVEN a prediction whose baseline covariance is finite but huge (1e280 m2), and one whose
  // products overflow to inf and inf - inf in the projection (1e308 m2 with a negative correlation)
  const CameraModel cam = window_camera(640, 480);
  DeputyPrediction p = predict(cam, 1, deputy_at(cam, {400.0, 200.0}, 12.0));
  for (const double v : {1e280, 1e308}) {
    p.P_r_sd_ned_m2 = Eigen::Matrix3d::Identity() * v;
    if (v > 1e300) p.P_r_sd_ned_m2(0, 1) = p.P_r_sd_ned_m2(1, 0) = -v;
    // WHEN its window is predicted (a half-width of 1e140 px does not fit an int)
    const SearchWindow w = predict_search_window(cam, p);
    // THEN it is the whole image, never more
    ASSERT_TRUE(w.ok()) << w.error;
    EXPECT_EQ(w.window.x0, 0) << v;
    EXPECT_EQ(w.window.y0, 0) << v;
    EXPECT_EQ(w.window.width, 640) << v;
    EXPECT_EQ(w.window.height, 480) << v;
  }
}

TEST(Tracker, TwoDeputiesCrossingKeepTheirIds) {
  const CameraModel cam = window_camera(640, 480);
  RendererParams rp;
  rp.cloud_cover = 0.3;
  const FrameRenderer renderer(cam, rp);
  DeputyTracker tracker(cam);
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  int measured[2] = {0, 0}, wrong = 0;
  const int frames = 30;
  for (int k = 0; k < frames; ++k) {
    const double s = static_cast<double>(k) / (frames - 1);
    const Eigen::Vector2d a(150.0 + 340.0 * s, 200.0 + 60.0 * s), b(490.0 - 340.0 * s, 240.0 + 10.0 * s);
    const Eigen::Vector3d ra = deputy_at(cam, a, 12.0), rb = deputy_at(cam, b, 9.0);
    const RenderedFrame f = renderer.render(k, {{1, ra, 0.65, 0.2, 0.6}, {2, rb, 0.65, 0.7, 0.6}});
    // Predictions off by a baseline error of about 3 cm.
    std::vector<DeputyPrediction> pred{predict(cam, 1, ra + 0.03 * Eigen::Vector3d(N(rng), N(rng), N(rng))),
                                       predict(cam, 2, rb + 0.03 * Eigen::Vector3d(N(rng), N(rng), N(rng)))};
    const FrameResult r = tracker.process(f.image, 1'000'000'000LL * k, pred);
    ASSERT_TRUE(r.ok()) << r.error;
    ASSERT_EQ(r.observations.size(), 2u);
    for (int i = 0; i < 2; ++i) {
      const DeputyObservation& o = r.observations[static_cast<std::size_t>(i)];
      EXPECT_EQ(o.deputy_id, i + 1);
      EXPECT_EQ(o.t_gps_ns, 1'000'000'000LL * k);
      if (!o.measured) continue;
      ++measured[i];
      const Eigen::Vector2d truth = f.truth[static_cast<std::size_t>(i)].pixel_px;
      if ((o.pixel_px - truth).norm() > 2.0) ++wrong;
      EXPECT_GT(o.cov_azel_rad2(0, 0), 0.0);
    }
  }
  std::printf("[ crossing ] measured %d and %d of %d frames, %d with the wrong ID\n", measured[0],
              measured[1], frames, wrong);
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(measured[0], frames - 4);  // the blobs merge for a frame or two at the crossing
  EXPECT_GE(measured[1], frames - 4);
}

TEST(Tracker, DeputyLeavingTheFieldOfViewIsLostAndReacquired) {
  const CameraModel cam = window_camera(640, 480);
  const FrameRenderer renderer(cam, RendererParams{});
  DeputyTracker tracker(cam);
  std::vector<TrackState> states;
  std::vector<bool> full_frame;
  for (int k = 0; k < 24; ++k) {
    // Out to the right from frame 8 to 15, back afterwards.
    const double x = k < 8 ? 320.0 + 30.0 * k : k < 16 ? 800.0 : 560.0 - 20.0 * (k - 16);
    const Eigen::Vector3d r = deputy_at(cam, {x, 240.0}, 10.0);
    const RenderedFrame f = renderer.render(k, {{7, r, 0.65, 0.3, 0.6}});
    const FrameResult res = tracker.process(f.image, k, {predict(cam, 7, r)});
    ASSERT_TRUE(res.ok()) << res.error;
    states.push_back(res.observations[0].state);
    full_frame.push_back(res.full_frame_search);
    if (k >= 9 && k < 16) {
      EXPECT_EQ(res.observations[0].reason, "predicted outside the field of view");
    }
  }
  EXPECT_EQ(states[0], TrackState::reacquired);  // a new deputy starts lost
  EXPECT_EQ(states[3], TrackState::tracking);
  EXPECT_EQ(states[12], TrackState::lost);
  EXPECT_EQ(tracker.state(7), TrackState::tracking);
  const auto back = std::find(states.begin() + 16, states.end(), TrackState::reacquired);
  ASSERT_NE(back, states.end()) << "never reacquired";
  EXPECT_TRUE(
      full_frame[static_cast<std::size_t>(back - states.begin())]);  // acquisition over the whole frame
  EXPECT_EQ(*(back + 1), TrackState::tracking);
}

TEST(Tracker, ConfidentlyWrongAttitudeIsReacquiredOnceLost) {
  // The attitude estimate is 2 deg off in heading but claims 0.1 deg (a heading held by a biased
  // magnetometer): the deputy sits 66 px from the prediction, far outside its gate. Once lost,
  // the gate widens by TrackerParams::lost_attitude_sigma_rad and the deputy is measured again.
  const CameraModel cam = window_camera(640, 480);
  const FrameRenderer renderer(cam, RendererParams{});
  const Eigen::Vector3d r = deputy_at(cam, {320.0, 240.0}, 10.0);
  DeputyPrediction p = predict(cam, 3, r);
  p.q_nb = Eigen::Quaterniond(Eigen::AngleAxisd(core::deg_to_rad(2.0), Eigen::Vector3d::UnitZ()));
  p.P_att_rad2 = Eigen::Matrix3d::Identity() * std::pow(core::deg_to_rad(0.1), 2);
  for (const double lost_sigma_rad : {0.0, TrackerParams{}.lost_attitude_sigma_rad}) {
    TrackerParams params;
    params.lost_attitude_sigma_rad = lost_sigma_rad;
    DeputyTracker tracker(cam, params);
    int measured = 0;
    for (int k = 0; k < 8; ++k) {
      const RenderedFrame f = renderer.render(k, {{3, r, 0.65, 0.3, 0.6}});
      const FrameResult res = tracker.process(f.image, k, {p});
      ASSERT_TRUE(res.ok()) << res.error;
      if (res.observations[0].measured) {
        ++measured;
        EXPECT_LT((res.observations[0].pixel_px - Eigen::Vector2d(320.0, 240.0)).norm(), 1.0);
        EXPECT_EQ(res.observations[0].state, TrackState::reacquired) << "frame " << k;
      } else {
        EXPECT_EQ(res.observations[0].reason, "no detection within the gate");
      }
    }
    if (lost_sigma_rad == 0.0) {
      EXPECT_EQ(measured, 0) << "the prediction's own gate should exclude a 2 deg error";
    } else {
      // A new deputy starts lost: the widened gate takes it at once (frame 0); tracking then
      // uses the prediction's own gate, misses until lost (frames 1-3) and reacquires (frame 4).
      // In the live swarm the estimator fuses the reacquired LOS and its heading comes right.
      EXPECT_EQ(measured, 2);
    }
  }
}

TEST(Tracker, BadInputIsAnErrorNotACrash) {
  const CameraModel cam = window_camera(640, 480);
  DeputyTracker tracker(cam);
  const Eigen::Vector3d r = deputy_at(cam, {300.0, 200.0}, 10.0);
  EXPECT_FALSE(tracker.process(Image{}, 0, {predict(cam, 1, r)}).ok());
  EXPECT_FALSE(tracker.process(Image(320, 240, PixelFormat::mono8), 0, {predict(cam, 1, r)}).ok());
  EXPECT_FALSE(tracker.process(Image(640, 480, PixelFormat::mono16), 0, {predict(cam, 1, r)}).ok());
  DeputyPrediction bad = predict(cam, 1, r);
  bad.q_nb.w() = NAN;
  const FrameResult res = tracker.process(Image(640, 480, PixelFormat::mono8), 0, {bad});
  ASSERT_TRUE(res.ok());
  ASSERT_EQ(res.observations.size(), 1u);
  EXPECT_FALSE(res.observations[0].measured);
  EXPECT_EQ(res.observations[0].reason, "non-finite or invalid prediction");
}

}  // namespace
}  // namespace coopnav::vision
