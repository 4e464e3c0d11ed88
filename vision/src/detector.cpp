#include "coopnav/vision/detector.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "coopnav/vision/temporal_background.hpp"
#include "cv_image.hpp"
#include "temporal_background_impl.hpp"

namespace coopnav::vision {
namespace {

struct Moments {
  double n = 0, w = 0, wx = 0, wy = 0;               // area and weighted sums (centroid)
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;  // unweighted sums (centroid noise)
  double peak = 0;
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;
  int fragments = 0;
  void add(const Moments& o) {
    n += o.n;
    w += o.w;
    wx += o.wx;
    wy += o.wy;
    sx += o.sx;
    sy += o.sy;
    sxx += o.sxx;
    syy += o.syy;
    sxy += o.sxy;
    peak = std::max(peak, o.peak);
    x_min = std::min(x_min, o.x_min);
    y_min = std::min(y_min, o.y_min);
    x_max = std::max(x_max, o.x_max);
    y_max = std::max(y_max, o.y_max);
    fragments += o.fragments;
  }
  double cx() const { return wx / w; }
  double cy() const { return wy / w; }
};

int odd_kernel(double expected_size_px, double scale) {
  int k = static_cast<int>(std::lround(scale * expected_size_px + 3.0));
  k = std::clamp(k, 3, 151);
  return k | 1;
}

}  // namespace

struct SmallTargetDetector::Impl {
  DetectorParams params;
  int kernel_size = 0;
  cv::Mat kernel;
  bool background_mode = false;
  double contrast_level = 0.0;  // background level of the unsmoothed contrast
  cv::Mat contrast8, tophat8, morph_tmp8, morph_closed8, contrast, smooth, smooth_signed, centroid_source,
      centroid_buf, background, diff, mask, labels, stats, centroids;
  std::vector<float> samples;
  std::array<std::vector<float>, 2> in_bin;
  std::vector<std::uint32_t> bins;
  std::vector<Moments> moments;
  std::vector<int> high, low_only;

  void set_kernel(double expected) {
    const int k = odd_kernel(expected, params.kernel_scale);
    if (k != kernel_size) {
      kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
      kernel_size = k;
    }
  }

  // Black-hat = closing - image, top-hat = image - opening, written as the separable rectangular
  // dilate/erode pair into reused buffers (cv::morphologyEx allocates its intermediate per call).
  void local_contrast(const cv::Mat& roi8) {
    const auto black_hat = [&](cv::Mat& out) {
      cv::dilate(roi8, morph_tmp8, kernel);
      cv::erode(morph_tmp8, morph_closed8, kernel);
      cv::subtract(morph_closed8, roi8, out);
    };
    const auto top_hat = [&](cv::Mat& out) {
      cv::erode(roi8, morph_tmp8, kernel);
      cv::dilate(morph_tmp8, morph_closed8, kernel);
      cv::subtract(roi8, morph_closed8, out);
    };
    switch (params.polarity) {
      case Polarity::dark:
        black_hat(contrast8);
        break;
      case Polarity::bright:
        top_hat(contrast8);
        break;
      case Polarity::either:
        black_hat(contrast8);
        top_hat(tophat8);
        cv::max(contrast8, tophat8, contrast8);
        break;
    }
    contrast8.convertTo(contrast, CV_32F);
  }

  // Matched filter for an extended target: segmentation runs on the contrast smoothed by a
  // Gaussian of about a sixth of the target; the centroid uses the unsmoothed contrast.
  static double smoothing_px(double expected) { return std::clamp(0.15 * expected, 0.7, 2.5); }

  // Difference to the registered background; the robust spread of the (smoothed) difference is
  // the noise of each.
  void background_contrast(const cv::Mat& roi8, double expected, double& median, double& sigma_raw,
                           double& sigma_smooth) {
    roi8.convertTo(diff, CV_32F);
    diff -= background;
    cv::GaussianBlur(diff, smooth_signed, cv::Size(0, 0), smoothing_px(expected));
    double level = 0.0, raw_level = 0.0;
    robust_stats(smooth_signed, false, level, sigma_smooth);
    robust_stats(diff, false, raw_level, sigma_raw);
    sigma_smooth = std::max(0.1 * params.min_noise_dn, sigma_smooth);
    sigma_raw = std::max(params.min_noise_dn, sigma_raw);
    diff -= level;
    smooth_signed -= level;
    switch (params.polarity) {
      case Polarity::dark:
        cv::max(-diff, 0.0, contrast);
        cv::max(-smooth_signed, 0.0, smooth);
        break;
      case Polarity::bright:
        cv::max(diff, 0.0, contrast);
        cv::max(smooth_signed, 0.0, smooth);
        break;
      case Polarity::either:
        contrast = cv::abs(diff);
        smooth = cv::abs(smooth_signed);
        break;
    }
    median = 0.0;
    contrast_level = 0.0;
    centroid_source = contrast;
  }

  // The regular subsample every robust statistic uses: about 16000 points, rows stepped by
  // `step`, columns offset per row; x + 1 stays inside the row (for neighbour differences).
  static int sample_step(const cv::Mat& m, double target = 16000.0) {
    return std::max(1, static_cast<int>(std::sqrt(static_cast<double>(m.total()) / target)));
  }

  // Median of a regular subsample of `m` (CV_32F), and the deviation 1.4826 * MAD; with
  // `horizontal_difference` the samples are m(x+1) - m(x) (pixel noise * sqrt(2), background removed).
  void robust_stats(const cv::Mat& m, bool horizontal_difference, double& median, double& sigma,
                    double target_samples = 16000.0) {
    const int step = sample_step(m, target_samples);
    samples.clear();
    for (int y = 0; y < m.rows; y += step) {
      const float* r = m.ptr<float>(y);
      for (int x = (y / step) % step; x + 1 < m.cols; x += step)
        samples.push_back(horizontal_difference ? r[x + 1] - r[x] : r[x]);
    }
    if (samples.empty()) {
      median = 0.0;
      sigma = params.min_noise_dn;
      return;
    }
    const std::size_t k = samples.size() / 2;
    median = select_kth(samples, k);
    for (float& v : samples) v = std::abs(v - static_cast<float>(median));
    sigma = 1.4826 * select_kth(samples, k);
    if (horizontal_difference) sigma /= std::sqrt(2.0);
  }

  // The same statistics of 8-bit data (values or neighbour differences) from a histogram: the
  // samples are integers, so the k-th value is read off the cumulative counts, exactly what
  // sorting the samples would give, in one pass.
  void robust_stats_u8(const cv::Mat& m, bool horizontal_difference, double& median, double& sigma) const {
    const int step = sample_step(m);
    constexpr int kOffset = 255;  // differences span -255..255
    std::array<std::uint32_t, 511> hist{};
    for (int y = 0; y < m.rows; y += step) {
      const std::uint8_t* r = m.ptr<std::uint8_t>(y);
      const int x_first = (y / step) % step;
      if (horizontal_difference) {
        for (int x = x_first; x + 1 < m.cols; x += step)
          ++hist[static_cast<std::size_t>(r[x + 1] - r[x] + kOffset)];
      } else {
        for (int x = x_first; x + 1 < m.cols; x += step) ++hist[static_cast<std::size_t>(r[x] + kOffset)];
      }
    }
    std::size_t n = 0;
    for (const std::uint32_t c : hist) n += c;
    if (n == 0) {
      median = 0.0;
      sigma = params.min_noise_dn;
      return;
    }
    const std::size_t k = n / 2;
    const auto kth = [k](const auto& h) {
      std::size_t c = 0;
      for (std::size_t i = 0; i < h.size(); ++i) {
        c += h[i];
        if (c > k) return static_cast<int>(i);
      }
      return static_cast<int>(h.size()) - 1;
    };
    const int med = kth(hist) - kOffset;
    std::array<std::uint32_t, 511> dev{};
    for (std::size_t i = 0; i < hist.size(); ++i)
      dev[static_cast<std::size_t>(std::abs(static_cast<int>(i) - kOffset - med))] += hist[i];
    median = med;
    sigma = 1.4826 * kth(dev);
    if (horizontal_difference) sigma /= std::sqrt(2.0);
  }

  // k-th smallest of `v` (what std::nth_element would put at k), by histograms over the value
  // range that narrow the candidates to the samples of one bin (repeated while that bin is
  // crowded, e.g. a flat contrast), then a selection among those. `v` keeps its values (reordered).
  double select_kth(std::vector<float>& v, std::size_t k) {
    constexpr int kBins = 1024;
    std::vector<float>* src = &v;
    for (int level = 0; level < 4 && src->size() > 256; ++level) {
      const auto [lo_it, hi_it] = std::minmax_element(src->begin(), src->end());
      const float lo = *lo_it, hi = *hi_it;
      if (!(hi > lo) || !std::isfinite(hi - lo)) break;
      const float scale = static_cast<float>(kBins) / (hi - lo);
      const auto bin_of = [&](float x) { return std::min(kBins - 1, static_cast<int>((x - lo) * scale)); };
      bins.assign(kBins, 0u);
      for (float x : *src) ++bins[static_cast<std::size_t>(bin_of(x))];
      std::size_t below = 0;
      int b = 0;
      for (; b < kBins; ++b) {
        if (below + bins[static_cast<std::size_t>(b)] > k) break;
        below += bins[static_cast<std::size_t>(b)];
      }
      std::vector<float>& dst = in_bin[static_cast<std::size_t>(level % 2)];
      dst.clear();
      for (float x : *src)
        if (bin_of(x) == b) dst.push_back(x);
      k -= below;
      src = &dst;
    }
    const auto mid = src->begin() + static_cast<std::ptrdiff_t>(k);
    std::nth_element(src->begin(), mid, src->end());
    return *mid;
  }

  // Local contrast by morphology. The pixel noise comes from neighbour differences of the raw
  // pixels; the threshold level and spread from the smoothed contrast itself (a max/min filter
  // output is neither zero-mean nor white).
  void morphology_stats(const cv::Mat& roi8, double expected, double& median, double& sigma_raw,
                        double& sigma_smooth) {
    double unused = 0.0;
    robust_stats_u8(roi8, true, unused, sigma_raw);
    sigma_raw = std::max(params.min_noise_dn, sigma_raw);
    double spread = 0.0;
    robust_stats_u8(contrast8, false, contrast_level, spread);
    const double s_px = smoothing_px(expected);
    cv::GaussianBlur(contrast, smooth, cv::Size(0, 0), s_px);
    double spread_smooth = 0.0;
    // The smoothed contrast is correlated over the Gaussian's width: a quarter of its pixels
    // carries nearly all of its statistics.
    robust_stats(smooth, false, median, spread_smooth, 4000.0);
    // The morphology output is not white: its smoothed spread is the threshold scale, but never
    // less than white pixel noise through the Gaussian, sigma / (2 sqrt(pi) s).
    sigma_smooth = std::max(spread_smooth, sigma_raw / (2.0 * std::sqrt(M_PI) * s_px));
    // The centroid uses the raw pixels against a local quadratic background (a cloud edge is
    // smooth over the aperture, the morphology output is not); either polarity keeps the
    // morphology output.
    if (params.polarity == Polarity::either) {
      centroid_source = contrast;
    } else {
      roi8.convertTo(centroid_buf, CV_32F, params.polarity == Polarity::dark ? -1.0 : 1.0);
      centroid_source = centroid_buf;
    }
    sigma_smooth = std::max(0.1 * params.min_noise_dn, sigma_smooth);
  }

  struct Aperture {
    bool valid = false;
    double cx = 0, cy = 0, snr = 0, elongation = 1;
    Eigen::Matrix2d cov_px2 = Eigen::Matrix2d::Identity();
  };

  using Surface = Eigen::Matrix<double, 6, 1>;  // a + b dx + c dy + d dx^2 + e dx dy + f dy^2

  static Eigen::Matrix<double, 6, 1> surface_basis(double dx, double dy) {
    Eigen::Matrix<double, 6, 1> g;
    g << 1.0, dx, dy, dx * dx, dx * dy, dy * dy;
    return g;
  }

  // Local background: a quadratic surface fitted to an annulus around the aperture, so that a
  // gradient or the curved end of a cloud does not pull the centroid.
  Surface annulus_surface(const cv::Mat& src, double cx, double cy, double r_in, double r_out) const {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Surface rhs = Surface::Zero();
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - r_out)));
    const int x1 = std::min(src.cols - 1, static_cast<int>(std::ceil(cx + r_out)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - r_out)));
    const int y1 = std::min(src.rows - 1, static_cast<int>(std::ceil(cy + r_out)));
    for (int y = y0; y <= y1; ++y) {
      const float* cr = src.ptr<float>(y);
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - cx, dy = y - cy, d2 = dx * dx + dy * dy;
        if (d2 < r_in * r_in || d2 > r_out * r_out) continue;
        const auto g = surface_basis(dx / r_out, dy / r_out);
        A += g * g.transpose();
        rhs += g * static_cast<double>(cr[x]);
      }
    }
    Surface flat = Surface::Zero();
    flat[0] = 0.0;
    if (A(0, 0) < 24.0) return flat;
    Surface q = A.ldlt().solve(rhs);
    if (!q.allFinite()) return flat;
    // Back to pixel units.
    q[1] /= r_out;
    q[2] /= r_out;
    q[3] /= r_out * r_out;
    q[4] /= r_out * r_out;
    q[5] /= r_out * r_out;
    return q;
  }

  struct ApertureSums {
    double n = 0, w = 0, wx = 0, wy = 0, dxx = 0, dyy = 0, dxy = 0, wpos = 0, mxx = 0, myy = 0, mxy = 0;
  };

  ApertureSums aperture_sums(const cv::Mat& src, double cx, double cy, double radius,
                             const Surface& q) const {
    ApertureSums s;
    const double r2 = radius * radius;
    const int x0 = std::max(0, static_cast<int>(std::floor(cx - radius)));
    const int x1 = std::min(src.cols - 1, static_cast<int>(std::ceil(cx + radius)));
    const int y0 = std::max(0, static_cast<int>(std::floor(cy - radius)));
    const int y1 = std::min(src.rows - 1, static_cast<int>(std::ceil(cy + radius)));
    for (int y = y0; y <= y1; ++y) {
      const float* cr = src.ptr<float>(y);
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - cx, dy = y - cy;
        if (dx * dx + dy * dy > r2) continue;
        const double v = static_cast<double>(cr[x]) - q.dot(surface_basis(dx, dy));
        s.n += 1;
        s.w += v;
        s.wx += v * x;
        s.wy += v * y;
        s.dxx += dx * dx;
        s.dyy += dy * dy;
        s.dxy += dx * dy;
        const double vp = std::max(0.0, v);
        s.wpos += vp;
        s.mxx += vp * dx * dx;
        s.myy += vp * dy * dy;
        s.mxy += vp * dx * dy;
      }
    }
    return s;
  }

  // Weighted centroid of the unsmoothed contrast in a circular aperture, re-centred a few times.
  // Weights are not clipped, so background noise adds variance but no pull towards the mask's
  // shape. Centroid noise: var(cx) = sigma^2 sum (x_i - cx)^2 / W^2.
  Aperture aperture_centroid(double cx, double cy, double radius, double sigma) const {
    Aperture a;
    ApertureSums s;
    for (int iter = 0; iter < 4; ++iter) {
      const Surface q = annulus_surface(centroid_source, cx, cy, radius + 1.0, radius + 4.0);
      s = aperture_sums(centroid_source, cx, cy, radius, q);
      if (s.n < 3 || s.w <= 0 || s.wpos <= 0) return a;
      const double nx = s.wx / s.w, ny = s.wy / s.w;
      if (std::hypot(nx - cx, ny - cy) > radius) return a;
      const bool converged = std::hypot(nx - cx, ny - cy) < 1e-3;
      cx = nx;
      cy = ny;
      if (converged) break;
    }
    a.valid = true;
    a.cx = cx;
    a.cy = cy;
    a.cov_px2 << s.dxx, s.dxy, s.dxy, s.dyy;
    a.cov_px2 *= sigma * sigma / (s.w * s.w);
    // The score comes from the local contrast (what separates a target from sky structure).
    const ApertureSums c = aperture_sums(contrast, cx, cy, radius,
                                         annulus_surface(contrast, cx, cy, radius + 1.0, radius + 4.0));
    a.snr = c.w / (sigma * std::sqrt(c.n));
    // Elongation: ratio of the principal second moments of the (positive) contrast.
    const double tr = (s.mxx + s.myy) / s.wpos, det = (s.mxx * s.myy - s.mxy * s.mxy) / (s.wpos * s.wpos);
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    const double l_max = 0.5 * tr + disc, l_min = std::max(1e-6, 0.5 * tr - disc);
    a.elongation = std::sqrt(l_max / l_min);
    return a;
  }

  void run(const cv::Point& origin, double expected, int max_detections, double median, double sigma,
           double sigma_smooth, DetectionResult& out) {
    out.noise_sigma_dn = sigma;
    const double t_low = median + params.low_threshold_sigma * sigma_smooth;
    const double t_high = median + params.high_threshold_sigma * sigma_smooth;
    cv::compare(smooth, t_low, mask, cv::CMP_GT);
    const int n_labels = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    out.components = std::max(0, n_labels - 1);
    moments.assign(static_cast<std::size_t>(std::max(1, n_labels)), Moments{});
    for (int l = 1; l < n_labels; ++l) {
      Moments& m = moments[static_cast<std::size_t>(l)];
      m.x_min = stats.at<int>(l, cv::CC_STAT_LEFT);
      m.y_min = stats.at<int>(l, cv::CC_STAT_TOP);
      m.x_max = m.x_min + stats.at<int>(l, cv::CC_STAT_WIDTH) - 1;
      m.y_max = m.y_min + stats.at<int>(l, cv::CC_STAT_HEIGHT) - 1;
      m.fragments = 1;
    }
    for (int y = 0; y < contrast.rows; ++y) {
      const int* lr = labels.ptr<int>(y);
      const float* cr = contrast.ptr<float>(y);
      const float* sr = smooth.ptr<float>(y);
      for (int x = 0; x < contrast.cols; ++x) {
        const int l = lr[x];
        if (l == 0) continue;
        Moments& m = moments[static_cast<std::size_t>(l)];
        const double w = std::max(0.0, static_cast<double>(cr[x]) - contrast_level);
        m.n += 1;
        m.w += w;
        m.wx += w * x;
        m.wy += w * y;
        m.sx += x;
        m.sy += y;
        m.sxx += static_cast<double>(x) * x;
        m.syy += static_cast<double>(y) * y;
        m.sxy += static_cast<double>(x) * y;
        m.peak = std::max(m.peak, static_cast<double>(sr[x]));
      }
    }
    // Hysteresis: components that reach the high threshold seed blobs; nearby pieces of the same
    // target (fragments, e.g. rotors apart from the body at low contrast) are merged into them.
    high.clear();
    low_only.clear();
    for (int l = 1; l < n_labels; ++l) {
      const Moments& m = moments[static_cast<std::size_t>(l)];
      if (m.w <= 0) continue;
      (m.peak >= t_high ? high : low_only).push_back(l);
    }
    std::sort(high.begin(), high.end(), [&](int a, int b) { return moments[a].w > moments[b].w; });
    if (high.size() > 512) high.resize(512);
    // A component much larger than the target (the target touching a cloud gap, say) is split
    // into its local maxima of the smoothed contrast.
    seeds.clear();
    const double split_extent = params.max_size_ratio * expected;
    for (int l : high) {
      const Moments& m = moments[static_cast<std::size_t>(l)];
      if (std::max(m.x_max - m.x_min + 1, m.y_max - m.y_min + 1) <= split_extent) {
        seeds.push_back(m);
        continue;
      }
      split_into_maxima(l, m, t_high, expected);
    }
    const double merge_radius = std::max(2.0, 0.6 * expected);
    std::vector<Moments>& blobs = blobs_;
    blobs.clear();
    for (const Moments& m : seeds) {
      bool merged = false;
      for (Moments& b : blobs) {
        if (std::hypot(b.cx() - m.cx(), b.cy() - m.cy()) <= merge_radius + 0.5 * (m.x_max - m.x_min)) {
          b.add(m);
          merged = true;
          break;
        }
      }
      if (!merged) blobs.push_back(m);
    }
    if (blobs.size() <= 64) {
      for (int l : low_only) {
        const Moments& m = moments[static_cast<std::size_t>(l)];
        if (m.n < 2) continue;
        for (Moments& b : blobs) {
          if (std::hypot(b.cx() - m.cx(), b.cy() - m.cy()) <= merge_radius) {
            b.add(m);
            break;
          }
        }
      }
    }
    out.detections.clear();
    for (const Moments& b : blobs) {
      if (b.n < params.min_area_px) continue;
      const double extent = std::max(b.x_max - b.x_min + 1, b.y_max - b.y_min + 1);
      const double ratio = std::min(extent / std::max(1.0, expected), params.max_size_ratio);
      if (ratio < params.min_size_ratio) continue;
      // The aperture follows the predicted size (with its uncertainty and the blur), not the
      // mask, which may have grown into neighbouring structure.
      const double radius = 0.5 * std::min(extent, 1.2 * expected) + 1.0;
      const Aperture a = aperture_centroid(b.cx(), b.cy(), radius, sigma);
      if (!a.valid) continue;
      Detection d;
      d.pixel_px = {origin.x + a.cx, origin.y + a.cy};
      const double floor = params.centroid_floor_px + 0.003 * extent;
      d.cov_px2 = (a.cov_px2 + floor * floor * Eigen::Matrix2d::Identity()) *
                  static_cast<double>(b.fragments * b.fragments);
      // Against a background difference the matched-filter peak is the SNR. A morphology output
      // still holds sky structure of the target's scale: there the SNR is taken in the aperture
      // against the annulus surface, which removes it.
      d.snr = background_mode ? (b.peak - median) / sigma_smooth : a.snr;
      d.elongation = a.elongation;
      const double log_ratio = std::min(0.0, std::log(ratio));  // only a too small blob is penalised
      // A multirotor is about isotropic (4-fold symmetric); cloud gaps and edges are elongated.
      d.score = d.snr * std::exp(-0.5 * log_ratio * log_ratio / (0.5 * 0.5)) *
                std::exp(-params.elongation_penalty * (a.elongation - 1.0)) / b.fragments;
      d.peak_contrast_dn = b.peak - median;  // on the smoothed contrast
      d.extent_px = extent;
      d.area_px = static_cast<int>(b.n);
      d.fragments = b.fragments;
      if (d.score < params.min_score) continue;
      out.detections.push_back(d);
    }
    std::sort(out.detections.begin(), out.detections.end(),
              [](const Detection& a, const Detection& b) { return a.score > b.score; });
    if (static_cast<int>(out.detections.size()) > max_detections)
      out.detections.resize(static_cast<std::size_t>(max_detections));
  }

  // Local maxima of `smooth` above t_high inside component l, strongest first, one per
  // expected/2 neighbourhood; each becomes a seed of its own.
  void split_into_maxima(int l, const Moments& m, double t_high, double expected) {
    maxima.clear();
    for (int y = std::max(1, m.y_min); y <= std::min(smooth.rows - 2, m.y_max); ++y) {
      const int* lr = labels.ptr<int>(y);
      const float* s0 = smooth.ptr<float>(y - 1);
      const float* s1 = smooth.ptr<float>(y);
      const float* s2 = smooth.ptr<float>(y + 1);
      for (int x = std::max(1, m.x_min); x <= std::min(smooth.cols - 2, m.x_max); ++x) {
        const float v = s1[x];
        if (lr[x] != l || v < t_high) continue;
        if (v < s1[x - 1] || v < s1[x + 1] || v < s0[x - 1] || v < s0[x] || v < s0[x + 1] || v < s2[x - 1] ||
            v < s2[x] || v < s2[x + 1])
          continue;
        maxima.push_back({v, x, y});
      }
    }
    std::sort(maxima.begin(), maxima.end(),
              [](const Maximum& a, const Maximum& b) { return a.value > b.value; });
    const double suppress = std::max(2.0, 0.5 * expected);
    int kept = 0;
    for (std::size_t i = 0; i < maxima.size() && kept < 8; ++i) {
      bool near = false;
      for (std::size_t j = 0; j < i && !near; ++j)
        near = maxima[j].kept && std::hypot(maxima[i].x - maxima[j].x, maxima[i].y - maxima[j].y) < suppress;
      if (near) continue;
      maxima[i].kept = true;
      ++kept;
      Moments s;
      s.n = expected * expected;
      s.w = maxima[i].value;
      s.wx = s.w * maxima[i].x;
      s.wy = s.w * maxima[i].y;
      s.peak = maxima[i].value;
      const int half = static_cast<int>(std::ceil(0.5 * expected));
      s.x_min = maxima[i].x - half;
      s.x_max = maxima[i].x + half;
      s.y_min = maxima[i].y - half;
      s.y_max = maxima[i].y + half;
      s.fragments = 1;
      seeds.push_back(s);
    }
  }

  struct Maximum {
    float value;
    int x, y;
    bool kept = false;
  };
  std::vector<Maximum> maxima;
  std::vector<Moments> seeds, blobs_;
};

SmallTargetDetector::SmallTargetDetector(const DetectorParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->params = params;
}
SmallTargetDetector::~SmallTargetDetector() = default;
SmallTargetDetector::SmallTargetDetector(SmallTargetDetector&&) noexcept = default;
SmallTargetDetector& SmallTargetDetector::operator=(SmallTargetDetector&&) noexcept = default;
const DetectorParams& SmallTargetDetector::params() const { return impl_->params; }

namespace {

std::string check_frame(const Image& frame, double expected) {
  if (frame.empty()) return "empty frame";
  if (!frame.consistent()) return "frame buffer does not match its size";
  if (frame.format != PixelFormat::mono8)
    return std::string("unsupported pixel format ") + to_string(frame.format) + " (mono8 expected)";
  if (!std::isfinite(expected) || expected <= 0.0 || expected > 1000.0)
    return "expected target size is not finite and positive";
  return {};
}

}  // namespace

void SmallTargetDetector::detect(const Image& frame, const PixelWindow& window, double expected,
                                 DetectionResult& out, const TemporalBackground* background) {
  out.detections.clear();
  out.components = 0;
  out.noise_sigma_dn = 0.0;
  out.error = check_frame(frame, expected);
  if (!out.ok()) return;
  const cv::Rect rect =
      cv::Rect(window.x0, window.y0, window.width, window.height) & cv::Rect(0, 0, frame.width, frame.height);
  out.window = {rect.x, rect.y, rect.width, rect.height};
  if (rect.width < 8 || rect.height < 8) {
    out.error = "window lies outside the frame or is smaller than 8x8 px";
    return;
  }
  const cv::Mat roi = as_mat(frame)(rect);
  impl_->set_kernel(expected);
  double median = 0.0, sigma = 1.0, sigma_smooth = 1.0;
  if (background != nullptr) {
    const auto& bg = background->impl();
    if (bg.frames.empty() || bg.frames.back().frame.data == nullptr ||
        bg.frames.back().frame.cols != frame.width || bg.frames.back().frame.rows != frame.height) {
      out.error = "temporal background does not hold this frame";
      return;
    }
    if (!bg.background_for(rect, impl_->background)) {
      out.error = "temporal background needs at least 3 earlier frames covering the window";
      return;
    }
    impl_->background_mode = true;
    impl_->background_contrast(roi, expected, median, sigma, sigma_smooth);
  } else {
    impl_->background_mode = false;
    impl_->local_contrast(roi);
    impl_->morphology_stats(roi, expected, median, sigma, sigma_smooth);
  }
  impl_->run(rect.tl(), expected, impl_->params.max_detections, median, sigma, sigma_smooth, out);
}

DetectionResult SmallTargetDetector::detect(const Image& frame, const PixelWindow& window, double expected,
                                            const TemporalBackground* background) {
  DetectionResult out;
  detect(frame, window, expected, out, background);
  return out;
}

void SmallTargetDetector::detect_full_frame(const Image& frame, double expected, DetectionResult& out) {
  out.detections.clear();
  out.error = check_frame(frame, expected);
  if (!out.ok()) return;
  out.window = {0, 0, frame.width, frame.height};
  if (frame.width < 8 || frame.height < 8) {
    out.error = "frame smaller than 8x8 px";
    return;
  }
  const cv::Mat full = as_mat(frame);
  impl_->set_kernel(expected);
  impl_->background_mode = false;
  impl_->local_contrast(full);
  double median = 0.0, sigma = 1.0;
  double sigma_smooth = 1.0;
  impl_->morphology_stats(full, expected, median, sigma, sigma_smooth);
  impl_->run({0, 0}, expected, impl_->params.max_detections_full_frame, median, sigma, sigma_smooth, out);
}

}  // namespace coopnav::vision
