#include "coopnav/vision/detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "coopnav/vision/renderer.hpp"
#include "coopnav/vision/temporal_background.hpp"
#include "vision_test_support.hpp"

namespace coopnav::vision {
namespace {

using testing::deputy_at;
using testing::window_camera;

constexpr double kCorrectRadiusPx = 2.0;
const PixelWindow kWholeWindow{0, 0, 200, 200};

struct Tally {
  int trials = 0, correct = 0, false_alarm_windows = 0;
  double sum_sq = 0.0;
  void score(const DetectionResult& r, const Eigen::Vector2d& truth) {
    ++trials;
    if (!r.detections.empty() && (r.detections.front().pixel_px - truth).norm() <= kCorrectRadiusPx) {
      ++correct;
      sum_sq += (r.detections.front().pixel_px - truth).squaredNorm();
    }
  }
  double rate() const { return static_cast<double>(correct) / trials; }
  double rms() const { return std::sqrt(sum_sq / std::max(1, correct)); }
};

TEST(Renderer, DeterministicPerSeedAndReturnsTruth) {
  const CameraModel cam = window_camera();
  RendererParams p;
  p.seed = 7;
  const FrameRenderer a(cam, p), b(cam, p);
  p.seed = 8;
  const FrameRenderer c(cam, p);
  const std::vector<RenderDeputy> deputies{{3, deputy_at(cam, {120.3, 80.7}, 12.0), 0.65, 0.3, 0.6}};
  const RenderedFrame fa = a.render(5, deputies), fb = b.render(5, deputies), fc = c.render(5, deputies);
  const RenderedFrame fa6 = a.render(6, deputies);
  EXPECT_EQ(fa.image.data, fb.image.data);
  EXPECT_NE(fa.image.data, fc.image.data);
  EXPECT_NE(fa.image.data, fa6.image.data);  // fresh noise per frame
  ASSERT_EQ(fa.truth.size(), 1u);
  EXPECT_EQ(fa.truth[0].deputy_id, 3);
  EXPECT_TRUE(fa.truth[0].in_view);
  EXPECT_NEAR(fa.truth[0].pixel_px.x(), 120.3, 1e-9);
  EXPECT_NEAR(fa.truth[0].size_px, 12.0, 1e-9);
  // The deputy darkens the sky where it is drawn.
  EXPECT_LT(fa.image.row(81)[120], fa.image.row(20)[120]);
  const RenderedFrame behind = a.render(0, {{4, Eigen::Vector3d(0, 0, -30), 0.65, 0.0, 0.6}});
  EXPECT_FALSE(behind.truth[0].in_view);
}

TEST(Renderer, AngularSizeFollowsRange) {
  const CameraModel cam = window_camera();
  const FrameRenderer r(cam, RendererParams{});
  const auto near = r.render(0, {{1, Eigen::Vector3d(0, 0, 40), 0.65, 0.0, 0.6}});
  const auto far = r.render(0, {{1, Eigen::Vector3d(0, 0, 100), 0.65, 0.0, 0.6}});
  EXPECT_NEAR(near.truth[0].size_px, 0.65 * 1900 / 40, 1e-9);
  EXPECT_NEAR(far.truth[0].size_px / near.truth[0].size_px, 0.4, 1e-12);
}

TEST(Detector, SkyFramesAtLeast99PercentCorrectAndSubPixel) {
  const CameraModel cam = window_camera();
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  SmallTargetDetector detector;
  Tally tally;
  int false_alarms = 0;
  for (int i = 0; i < 200; ++i) {
    RendererParams p;
    p.seed = 1000 + static_cast<std::uint64_t>(i);
    p.blur_sigma_px = 0.5 + U(rng);
    p.cloud_cover = 0.6 * U(rng);
    p.exposure_gain = 0.8 + 0.4 * U(rng);
    const FrameRenderer renderer(cam, p);
    const double size = 6.0 + 14.0 * U(rng);
    const Eigen::Vector2d px(99.5 + 80.0 * (U(rng) - 0.5), 99.5 + 80.0 * (U(rng) - 0.5));
    const RenderDeputy d{1, deputy_at(cam, px, size), 0.65, 2 * M_PI * U(rng), 0.3 + 0.45 * U(rng)};
    const RenderedFrame frame = renderer.render(i, {d});
    const double predicted_size = size * (0.85 + 0.3 * U(rng));
    const DetectionResult r = detector.detect(frame.image, kWholeWindow, predicted_size);
    ASSERT_TRUE(r.ok()) << r.error;
    tally.score(r, frame.truth[0].pixel_px);
    for (std::size_t k = 1; k < r.detections.size(); ++k)
      if ((r.detections[k].pixel_px - px).norm() > kCorrectRadiusPx) ++false_alarms;
  }
  std::printf("[ sky ] %d/%d correct (%.1f %%), centroid RMS %.3f px, %d secondary detections\n",
              tally.correct, tally.trials, 100.0 * tally.rate(), tally.rms(), false_alarms);
  EXPECT_GE(tally.rate(), 0.99);
  EXPECT_LE(tally.rms(), 0.3);
}

TEST(Detector, TargetFreeSkyWindowsFalseAlarmsBounded) {
  const CameraModel cam = window_camera();
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  SmallTargetDetector detector;
  int windows_with_alarm = 0, alarms = 0;
  for (int i = 0; i < 200; ++i) {
    RendererParams p;
    p.seed = 5000 + static_cast<std::uint64_t>(i);
    p.cloud_cover = 0.7 * U(rng);
    const FrameRenderer renderer(cam, p);
    const RenderedFrame frame = renderer.render(i, {});
    const DetectionResult r = detector.detect(frame.image, kWholeWindow, 6.0 + 14.0 * U(rng));
    ASSERT_TRUE(r.ok()) << r.error;
    alarms += static_cast<int>(r.detections.size());
    windows_with_alarm += r.detections.empty() ? 0 : 1;
  }
  std::printf("[ sky, no target ] %d/200 windows with a false alarm, %d false alarms\n", windows_with_alarm,
              alarms);
  // Sky structure (cloud gaps and edges) of the target's size passes as a blob now and then; the
  // tracker's gating takes care of the rest. Bound: 15 % of the windows.
  EXPECT_LE(windows_with_alarm, 30);
}

// Ground texture moving under the chief; the deputy moves against it.
struct GroundRun {
  Tally temporal, single;
  int temporal_alarm_windows = 0;
};

// 360x360 frames searched in their central 200x200 window, so that the earlier frames (up to
// 70 px of motion back) still cover it, as they do inside a full-size frame.
GroundRun run_ground(int trials, bool with_target) {
  const CameraModel cam = window_camera(360, 360);
  const PixelWindow window{80, 80, 200, 200};
  std::mt19937 rng(with_target ? 99 : 199);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  DetectorParams dp;
  dp.polarity = Polarity::either;
  SmallTargetDetector detector(dp);
  GroundRun out;
  for (int i = 0; i < trials; ++i) {
    RendererParams p;
    p.background = Background::ground;
    p.seed = 9000 + static_cast<std::uint64_t>(i) + (with_target ? 0 : 50000);
    p.blur_sigma_px = 0.5 + 0.8 * U(rng);
    p.ground_margin_px = 110;
    const FrameRenderer renderer(cam, p);
    const double heading = 2 * M_PI * U(rng);
    const Eigen::Vector2d v = (8.0 + 6.0 * U(rng)) * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d w(2.0 * (U(rng) - 0.5), 2.0 * (U(rng) - 0.5));
    const Eigen::Vector2d o0(200.0 * (U(rng) - 0.5), 200.0 * (U(rng) - 0.5));
    const Eigen::Vector2d p0(179.5 + 60.0 * (U(rng) - 0.5), 179.5 + 60.0 * (U(rng) - 0.5));
    const double size = 6.0 + 14.0 * U(rng);
    const double darkness = (U(rng) < 0.5 ? -1.0 : 1.0) * (0.3 + 0.3 * U(rng));
    const double yaw = 2 * M_PI * U(rng);
    TemporalBackground history;
    RenderedFrame frame;
    const int frames = 6;
    for (int k = 0; k < frames; ++k) {
      std::vector<RenderDeputy> deputies;
      if (with_target) deputies.push_back({1, deputy_at(cam, p0 + k * w, size), 0.65, yaw, darkness});
      renderer.render_into(frame, i * 10 + k, deputies, o0 + k * v);
      // Predicted motion from the navigation state: right on average, 0.7 px noise per axis.
      const Eigen::Vector2d predicted =
          k == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(v + 0.7 * Eigen::Vector2d(N(rng), N(rng)));
      EXPECT_EQ(history.push(frame.image, predicted), "");
    }
    const DetectionResult r = detector.detect(frame.image, window, size, &history);
    EXPECT_TRUE(r.ok()) << r.error;
    if (with_target) {
      out.temporal.score(r, frame.truth[0].pixel_px);
      out.single.score(detector.detect(frame.image, window, size), frame.truth[0].pixel_px);
    } else {
      out.temporal_alarm_windows += r.detections.empty() ? 0 : 1;
    }
  }
  return out;
}

TEST(Detector, GroundWithTemporalBackgroundAtLeast95PercentCorrect) {
  const GroundRun run = run_ground(100, true);
  std::printf(
      "[ ground ] temporal background %d/%d correct (%.1f %%), centroid RMS %.3f px; "
      "single frame %.1f %% correct\n",
      run.temporal.correct, run.temporal.trials, 100.0 * run.temporal.rate(), run.temporal.rms(),
      100.0 * run.single.rate());
  EXPECT_GE(run.temporal.rate(), 0.95);
}

TEST(Detector, TargetFreeGroundWindowsFalseAlarmsBounded) {
  const GroundRun run = run_ground(50, false);
  std::printf("[ ground, no target ] %d/50 windows with a false alarm (temporal background)\n",
              run.temporal_alarm_windows);
  EXPECT_LE(run.temporal_alarm_windows, 5);
}

TEST(Detector, FullFrameAcquisitionFindsTheDeputy) {
  const CameraModel cam = window_camera(1600, 1200);
  const FrameRenderer renderer(cam, RendererParams{});
  const RenderedFrame frame =
      renderer.render(0, {{1, deputy_at(cam, {1234.4, 321.6}, 10.0), 0.65, 0.4, 0.5}});
  SmallTargetDetector detector;
  DetectionResult r;
  detector.detect_full_frame(frame.image, 10.0, r);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_FALSE(r.detections.empty());
  EXPECT_LT((r.detections.front().pixel_px - frame.truth[0].pixel_px).norm(), 1.0);
}

TEST(Detector, CovarianceGrowsForFaintAndLargeBlobs) {
  const CameraModel cam = window_camera();
  SmallTargetDetector detector;
  RendererParams p;
  p.cloud_cover = 0.0;
  const FrameRenderer renderer(cam, p);
  auto cov_of = [&](double size, double darkness) {
    const auto f = renderer.render(1, {{1, deputy_at(cam, {100.2, 99.6}, size), 0.65, 0.0, darkness}});
    const auto r = detector.detect(f.image, kWholeWindow, size);
    EXPECT_FALSE(r.detections.empty());
    return r.detections.empty() ? 0.0 : r.detections.front().cov_px2.trace();
  };
  EXPECT_GT(cov_of(10.0, 0.3), 1.5 * cov_of(10.0, 0.75));  // faint
  EXPECT_GT(cov_of(20.0, 0.6), 1.2 * cov_of(8.0, 0.6));    // large
}

TEST(Detector, BadInputIsAnErrorNotACrash) {
  SmallTargetDetector detector;
  EXPECT_FALSE(detector.detect(Image{}, kWholeWindow, 10.0).ok());
  Image color(200, 200, PixelFormat::bgr8);
  EXPECT_NE(detector.detect(color, kWholeWindow, 10.0).error.find("bgr8"), std::string::npos);
  Image wrong(200, 200, PixelFormat::mono8);
  wrong.data.resize(100);
  EXPECT_FALSE(detector.detect(wrong, kWholeWindow, 10.0).ok());
  const Image good(200, 200, PixelFormat::mono8);
  EXPECT_FALSE(detector.detect(good, {500, 500, 200, 200}, 10.0).ok());
  EXPECT_FALSE(detector.detect(good, kWholeWindow, NAN).ok());
  EXPECT_FALSE(detector.detect(good, kWholeWindow, -3.0).ok());
  TemporalBackground empty_history;
  EXPECT_FALSE(detector.detect(good, kWholeWindow, 10.0, &empty_history).ok());
  EXPECT_NE(empty_history.push(good, {NAN, 0.0}), "");
  EXPECT_NE(empty_history.push(color, {0.0, 0.0}), "");
  EXPECT_EQ(empty_history.earlier_frames(), 0);
  DetectionResult r;
  detector.detect_full_frame(Image(4, 4, PixelFormat::mono8), 5.0, r);
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace coopnav::vision
