#include "coopnav/vision/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "cv_image.hpp"

namespace coopnav::vision {
namespace {

constexpr int kSupersample = 8;  // sub-pixel coverage of the deputy shape
constexpr int kShiftBits = 4;    // fractional coordinates for OpenCV's drawing functions
constexpr double kShiftScale = 1 << kShiftBits;

// Sum of value-noise octaves, normalised to zero mean and unit deviation.
cv::Mat fractal_noise(cv::RNG& rng, cv::Size size, int base_cells, int octaves, double persistence) {
  cv::Mat acc = cv::Mat::zeros(size, CV_32F), up;
  double amp = 1.0;
  for (int o = 0; o < octaves; ++o) {
    const int cells = base_cells << o;
    const int cx = std::max(2, cells), cy = std::max(2, cells * size.height / std::max(1, size.width));
    cv::Mat grid(cy + 1, cx + 1, CV_32F);
    rng.fill(grid, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::resize(grid, up, size, 0, 0, cv::INTER_CUBIC);
    acc += amp * up;
    amp *= persistence;
  }
  cv::Scalar mean, dev;
  cv::meanStdDev(acc, mean, dev);
  acc = (acc - mean[0]) / std::max(1e-9, dev[0]);
  return acc;
}

cv::Mat smoothstep(const cv::Mat& x, double lo, double hi) {
  cv::Mat t = (x - lo) / (hi - lo);
  cv::min(cv::max(t, 0.0), 1.0, t);
  cv::Mat t2 = t.mul(t);
  return t2.mul(3.0 - 2.0 * t);
}

cv::Mat make_sky(const RendererParams& p, cv::Size size, cv::RNG& rng) {
  cv::Mat sky(size, CV_32F);
  for (int y = 0; y < size.height; ++y) {
    const double f = std::pow(static_cast<double>(y) / std::max(1, size.height - 1), 1.3);
    sky.row(y).setTo(p.sky_zenith_dn + (p.sky_horizon_dn - p.sky_zenith_dn) * f);
  }
  if (p.cloud_cover <= 0.0) return sky;
  // Soft cumulus: a few octaves only, then smoothed, so cloud edges are diffuse as seen through a
  // narrow field of view.
  cv::Mat shape = fractal_noise(rng, size, 2, 5, 0.5);
  cv::GaussianBlur(shape, shape, cv::Size(0, 0), 4.0);
  cv::Mat shade = fractal_noise(rng, size, 2, 3, 0.5);
  cv::GaussianBlur(shade, shade, cv::Size(0, 0), 4.0);
  // Threshold the shape field so that roughly cloud_cover of the sky is covered.
  const double t = 1.6 * (1.0 - 2.0 * std::clamp(p.cloud_cover, 0.0, 1.0));
  const cv::Mat density = smoothstep(shape, t - 0.5, t + 0.9);
  const double cloud_dn = std::min(250.0, p.sky_horizon_dn + 20.0);
  const cv::Mat cloud = cloud_dn + 6.0 * shade;  // darker bases, brighter tops
  return sky.mul(1.0 - density) + cloud.mul(density);
}

cv::Mat make_ground(const RendererParams& p, cv::Size size, cv::RNG& rng) {
  cv::Mat g = p.ground_mean_dn + 0.55 * p.ground_contrast_dn * fractal_noise(rng, size, 3, 4, 0.5);
  // Fields: polygons of their own brightness.
  const int fields = size.area() / 40000 + 6;
  for (int i = 0; i < fields; ++i) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const double r = rng.uniform(40.0, 220.0), a0 = rng.uniform(0.0, CV_PI);
    std::vector<cv::Point> poly;
    for (int k = 0; k < 4; ++k) {
      const double a = a0 + k * CV_PI / 2 + rng.uniform(-0.3, 0.3), rr = r * rng.uniform(0.6, 1.2);
      poly.emplace_back(c.x + static_cast<int>(rr * std::cos(a)), c.y + static_cast<int>(rr * std::sin(a)));
    }
    cv::fillConvexPoly(g, poly, cv::Scalar(p.ground_mean_dn + rng.uniform(-0.8, 0.8) * p.ground_contrast_dn),
                       cv::LINE_AA);
  }
  // Roads and tracks.
  for (int i = 0; i < fields / 3 + 2; ++i) {
    const cv::Point a(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Point b(rng.uniform(0, size.width), rng.uniform(0, size.height));
    cv::line(g, a, b, cv::Scalar(p.ground_mean_dn + rng.uniform(0.5, 1.1) * p.ground_contrast_dn),
             rng.uniform(2, 7), cv::LINE_AA);
  }
  // Bushes, rocks and shadows: blobs of the deputies' size, the clutter that defeats single frames.
  const int blobs = size.area() / 1500;
  for (int i = 0; i < blobs; ++i) {
    const cv::Point c(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Size axes(rng.uniform(2, 10), rng.uniform(2, 10));
    cv::ellipse(g, c, axes, rng.uniform(0.0, 180.0), 0, 360,
                cv::Scalar(p.ground_mean_dn + rng.uniform(-1.4, 1.0) * p.ground_contrast_dn), cv::FILLED,
                cv::LINE_AA);
  }
  cv::Mat fine(size, CV_32F);
  rng.fill(fine, cv::RNG::NORMAL, 0.0, 0.12 * p.ground_contrast_dn);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 0.8);
  g += fine;
  cv::GaussianBlur(g, g, cv::Size(0, 0), 1.0);  // band-limited, so sub-pixel shifts stay faithful
  return g;
}

cv::Point fixed(double x, double y) {
  return {static_cast<int>(std::lround(x * kShiftScale)), static_cast<int>(std::lround(y * kShiftScale))};
}

// Multirotor seen from below or the side, supersampled coverage in [0, 1] of an n x n patch whose
// top-left pixel is p0; the shape's centre of mass falls on `centre_px` exactly (4-fold symmetry).
void draw_multirotor(cv::Mat& hires, cv::Mat& coverage, const Eigen::Vector2d& centre_px, const cv::Point& p0,
                     int n, double size_px, double yaw_rad) {
  const int hs = n * kSupersample;
  hires.create(hs, hs, CV_8U);
  hires.setTo(0);
  const double S = kSupersample;
  const double hx = (centre_px.x() - p0.x + 0.5) * S - 0.5, hy = (centre_px.y() - p0.y + 0.5) * S - 0.5;
  const double s = size_px * S;
  const double rotor_r = 0.17 * s, arm_r = 0.5 * s - rotor_r, arm_half_w = std::max(0.6, 0.035 * s);
  for (int k = 0; k < 4; ++k) {
    const double a = yaw_rad + CV_PI / 4 + k * CV_PI / 2;
    const double ca = std::cos(a), sa = std::sin(a);
    const double ex = hx + arm_r * ca, ey = hy + arm_r * sa;
    // Spinning rotors blur to a partial disc.
    cv::circle(hires, fixed(ex, ey), static_cast<int>(std::lround(rotor_r * kShiftScale)), cv::Scalar(110),
               cv::FILLED, cv::LINE_AA, kShiftBits);
    const cv::Point arm[4] = {
        fixed(hx - sa * arm_half_w, hy + ca * arm_half_w), fixed(ex - sa * arm_half_w, ey + ca * arm_half_w),
        fixed(ex + sa * arm_half_w, ey - ca * arm_half_w), fixed(hx + sa * arm_half_w, hy - ca * arm_half_w)};
    cv::fillConvexPoly(hires, arm, 4, cv::Scalar(255), cv::LINE_AA, kShiftBits);
    cv::circle(hires, fixed(ex, ey), static_cast<int>(std::lround(std::max(0.6, 0.05 * s) * kShiftScale)),
               cv::Scalar(255), cv::FILLED, cv::LINE_AA, kShiftBits);
  }
  cv::circle(hires, fixed(hx, hy), static_cast<int>(std::lround(0.13 * s * kShiftScale)), cv::Scalar(255),
             cv::FILLED, cv::LINE_AA, kShiftBits);
  cv::Mat small;
  cv::resize(hires, small, cv::Size(n, n), 0, 0, cv::INTER_AREA);
  small.convertTo(coverage, CV_32F, 1.0 / 255.0);
}

}  // namespace

struct FrameRenderer::Impl {
  CameraModel camera;
  RendererParams params;
  cv::Mat static_scene;  // sky, or the ground texture with margins (CV_32F)
  mutable cv::Mat scene, sigma, noise, hires, coverage;
};

FrameRenderer::FrameRenderer(const CameraModel& camera, const RendererParams& params)
    : impl_(std::make_unique<Impl>()) {
  impl_->camera = camera;
  impl_->params = params;
  cv::RNG rng(params.seed * 0x9E3779B97F4A7C15ULL + 17);
  const cv::Size size(std::max(1, camera.width_px), std::max(1, camera.height_px));
  if (params.background == Background::sky) {
    impl_->static_scene = make_sky(params, size, rng);
  } else {
    const int m = std::max(0, params.ground_margin_px);
    impl_->static_scene = make_ground(params, cv::Size(size.width + 2 * m, size.height + 2 * m), rng);
  }
}

FrameRenderer::~FrameRenderer() = default;
FrameRenderer::FrameRenderer(FrameRenderer&&) noexcept = default;
FrameRenderer& FrameRenderer::operator=(FrameRenderer&&) noexcept = default;

const CameraModel& FrameRenderer::camera() const { return impl_->camera; }

RenderedFrame FrameRenderer::render(std::int64_t frame_index, const std::vector<RenderDeputy>& deputies,
                                    const Eigen::Vector2d& ground_offset_px) const {
  RenderedFrame out;
  render_into(out, frame_index, deputies, ground_offset_px);
  return out;
}

void FrameRenderer::render_into(RenderedFrame& out, std::int64_t frame_index,
                                const std::vector<RenderDeputy>& deputies,
                                const Eigen::Vector2d& ground_offset_px) const {
  const Impl& I = *impl_;
  const RendererParams& p = I.params;
  const CameraModel& cam = I.camera;
  const cv::Size size(std::max(1, cam.width_px), std::max(1, cam.height_px));
  if (p.background == Background::sky) {
    I.static_scene.copyTo(I.scene);
  } else {
    const double m = std::max(0, p.ground_margin_px);
    const double ox = std::isfinite(ground_offset_px.x()) ? ground_offset_px.x() : 0.0;
    const double oy = std::isfinite(ground_offset_px.y()) ? ground_offset_px.y() : 0.0;
    const cv::Matx23d M(1, 0, m - ox, 0, 1, m - oy);  // scene(x) = texture(x + margin - offset)
    cv::warpAffine(I.static_scene, I.scene, M, size, cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
  }

  out.truth.clear();
  for (const RenderDeputy& d : deputies) {
    RenderedDeputy t;
    t.deputy_id = d.deputy_id;
    const double range = d.r_cd_cv_m.norm();
    const auto px = pixel_from_los(cam, d.r_cd_cv_m);
    if (px && range > 0.0 && std::isfinite(range)) {
      t.pixel_px = *px;
      t.size_px = d.span_m * cam.fx_px / range;
      t.in_view = in_image(cam, *px);
      const int half = static_cast<int>(std::ceil(0.5 * t.size_px + 3.0 * p.blur_sigma_px + 2.0));
      const cv::Point p0(static_cast<int>(std::lround(px->x())) - half,
                         static_cast<int>(std::lround(px->y())) - half);
      const int n = 2 * half + 1;
      const cv::Rect patch(p0, cv::Size(n, n));
      const cv::Rect visible = patch & cv::Rect(cv::Point(0, 0), size);
      if (visible.area() > 0 && t.size_px > 0.05 && t.size_px < 4.0 * size.width) {
        draw_multirotor(I.hires, I.coverage, *px, p0, n, t.size_px, d.yaw_rad);
        if (p.blur_sigma_px > 0.05) cv::GaussianBlur(I.coverage, I.coverage, cv::Size(0, 0), p.blur_sigma_px);
        cv::Mat roi = I.scene(visible);
        const cv::Mat cov = I.coverage(cv::Rect(visible.tl() - p0, visible.size()));
        const cv::Mat factor = 1.0 - d.darkness * cov;
        cv::multiply(roi, factor, roi);  // writes into the scene
      }
    }
    out.truth.push_back(t);
  }

  // Exposure, shot noise and read noise, then quantisation to 8 bits.
  I.scene *= p.exposure_gain;
  cv::max(I.scene, 0.0, I.sigma);
  I.sigma = I.sigma / std::max(1e-6, p.electrons_per_dn) + p.read_noise_dn * p.read_noise_dn;
  cv::sqrt(I.sigma, I.sigma);
  I.noise.create(size, CV_32F);
  cv::RNG rng(p.seed * 0xD1B54A32D192ED03ULL +
              static_cast<std::uint64_t>(frame_index) * 0x9E3779B97F4A7C15ULL + 1);
  rng.fill(I.noise, cv::RNG::NORMAL, 0.0, 1.0);
  I.scene += I.noise.mul(I.sigma);
  if (out.image.width != size.width || out.image.height != size.height ||
      out.image.format != PixelFormat::mono8 || !out.image.consistent())
    out.image = Image(size.width, size.height, PixelFormat::mono8);
  cv::Mat dst = as_mat(out.image);
  I.scene.convertTo(dst, CV_8U);
}

}  // namespace coopnav::vision
