// Vision hot paths: windowed detection, full-frame acquisition, temporal-background window,
// rendering and LOS conversion. Frames are rendered once outside the timed loops.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "coopnav/vision/azel.hpp"
#include "coopnav/vision/camera_model.hpp"
#include "coopnav/vision/detector.hpp"
#include "coopnav/vision/renderer.hpp"
#include "coopnav/vision/temporal_background.hpp"

namespace cv_ = coopnav::vision;

namespace {

// One core: OpenCV's own worker threads off, so that CPU and wall time are the cost on one core.
[[maybe_unused]] const bool kSingleThreaded = (cv::setNumThreads(1), true);

cv_::CameraModel flea(int w = 1600, int h = 1200) {
  cv_::CameraModel c;
  c.fx_px = c.fy_px = 1900.0;
  c.cx_px = 0.5 * (w - 1);
  c.cy_px = 0.5 * (h - 1);
  c.width_px = w;
  c.height_px = h;
  c.distortion_model = cv_::DistortionModel::radtan;
  c.distortion = {-0.25, 0.08, 1e-4, -2e-4, 0.01};
  return c;
}

cv_::RenderDeputy deputy_at(const cv_::CameraModel& cam, double u, double v, double size_px) {
  return {1, *cv_::los_from_pixel(cam, {u, v}) * (0.65 * cam.fx_px / size_px), 0.65, 0.3, 0.5};
}

void BM_WindowedDetection200(benchmark::State& state) {
  const auto cam = flea();
  const cv_::FrameRenderer renderer(cam, cv_::RendererParams{});
  const auto frame = renderer.render(0, {deputy_at(cam, 812.3, 590.6, 12.0)});
  cv_::SmallTargetDetector detector;
  cv_::DetectionResult result;
  for (auto _ : state) {
    detector.detect(frame.image, {700, 500, 200, 200}, 12.0, result);
    benchmark::DoNotOptimize(result.detections.data());
  }
}
BENCHMARK(BM_WindowedDetection200)->Unit(benchmark::kMillisecond);

void BM_FullFrameAcquisition1600x1200(benchmark::State& state) {
  const auto cam = flea();
  const cv_::FrameRenderer renderer(cam, cv_::RendererParams{});
  const auto frame = renderer.render(0, {deputy_at(cam, 1234.5, 321.2, 10.0)});
  cv_::SmallTargetDetector detector;
  cv_::DetectionResult result;
  for (auto _ : state) {
    detector.detect_full_frame(frame.image, 10.0, result);
    benchmark::DoNotOptimize(result.detections.data());
  }
}
BENCHMARK(BM_FullFrameAcquisition1600x1200)->Unit(benchmark::kMillisecond);

void BM_TemporalBackgroundWindow200(benchmark::State& state) {
  const auto cam = flea(640, 480);
  cv_::RendererParams p;
  p.background = cv_::Background::ground;
  const cv_::FrameRenderer renderer(cam, p);
  cv_::TemporalBackground history;
  cv_::RenderedFrame frame;
  for (int k = 0; k < 6; ++k) {
    renderer.render_into(frame, k, {deputy_at(cam, 320.0, 240.0, 12.0)}, Eigen::Vector2d(9.0 * k, 3.0 * k));
    history.push(frame.image, k == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(9.3, 2.8));
  }
  cv_::DetectorParams dp;
  dp.polarity = cv_::Polarity::either;
  cv_::SmallTargetDetector detector(dp);
  cv_::DetectionResult result;
  for (auto _ : state) {
    detector.detect(frame.image, {220, 140, 200, 200}, 12.0, result, &history);
    benchmark::DoNotOptimize(result.detections.data());
  }
}
BENCHMARK(BM_TemporalBackgroundWindow200)->Unit(benchmark::kMillisecond);

void BM_RenderSkyFrame1600x1200(benchmark::State& state) {
  const auto cam = flea();
  const cv_::FrameRenderer renderer(cam, cv_::RendererParams{});
  cv_::RenderedFrame frame;
  const std::vector<cv_::RenderDeputy> deputies{deputy_at(cam, 800.0, 600.0, 14.0),
                                                deputy_at(cam, 300.0, 900.0, 8.0)};
  std::int64_t k = 0;
  for (auto _ : state) {
    renderer.render_into(frame, k++, deputies);
    benchmark::DoNotOptimize(frame.image.data.data());
  }
}
BENCHMARK(BM_RenderSkyFrame1600x1200)->Unit(benchmark::kMillisecond);

void BM_LosFromPixelRadtan(benchmark::State& state) {
  const auto cam = flea();
  double u = 10.0;
  for (auto _ : state) {
    u = u > 1590.0 ? 10.0 : u + 7.3;
    benchmark::DoNotOptimize(cv_::los_from_pixel(cam, {u, 0.6 * u}));
  }
}
BENCHMARK(BM_LosFromPixelRadtan);

void BM_PixelFromLosRadtan(benchmark::State& state) {
  const auto cam = flea();
  double x = -0.3;
  for (auto _ : state) {
    x = x > 0.3 ? -0.3 : x + 0.001;
    benchmark::DoNotOptimize(cv_::pixel_from_los(cam, {x, 0.5 * x, 1.0}));
  }
}
BENCHMARK(BM_PixelFromLosRadtan);

void BM_AzElWithCovarianceFromPixel(benchmark::State& state) {
  const auto cam = flea();
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 0.09;
  double u = 10.0;
  for (auto _ : state) {
    u = u > 1590.0 ? 10.0 : u + 7.3;
    benchmark::DoNotOptimize(cv_::azel_from_pixel(cam, {u, 0.6 * u}, cov));
  }
}
BENCHMARK(BM_AzElWithCovarianceFromPixel);

}  // namespace
