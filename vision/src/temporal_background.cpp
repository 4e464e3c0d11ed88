#include "coopnav/vision/temporal_background.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "cv_image.hpp"
#include "temporal_background_impl.hpp"

namespace coopnav::vision {

TemporalBackground::TemporalBackground(const TemporalBackgroundParams& params)
    : impl_(std::make_unique<Impl>()) {
  impl_->params = params;
  impl_->params.history_frames = std::clamp(params.history_frames, 1, 15);
}
TemporalBackground::~TemporalBackground() = default;
TemporalBackground::TemporalBackground(TemporalBackground&&) noexcept = default;
TemporalBackground& TemporalBackground::operator=(TemporalBackground&&) noexcept = default;

std::string TemporalBackground::push(const Image& frame, const Eigen::Vector2d& motion) {
  if (!frame.consistent()) return "empty or inconsistent frame";
  if (frame.format != PixelFormat::mono8)
    return std::string("unsupported pixel format ") + to_string(frame.format);
  if (!motion.allFinite()) return "non-finite predicted image motion";
  Impl& I = *impl_;
  if (!I.frames.empty() &&
      (I.frames.back().frame.cols != frame.width || I.frames.back().frame.rows != frame.height))
    I.frames.clear();
  for (auto& s : I.frames) s.offset_px += motion;
  Impl::Stored next;
  if (static_cast<int>(I.frames.size()) > I.params.history_frames) {
    next.frame = std::move(I.frames.front().frame);  // reuse the oldest buffer
    I.frames.pop_front();
  }
  as_mat(frame).copyTo(next.frame);
  next.offset_px.setZero();
  I.frames.push_back(std::move(next));
  return {};
}

int TemporalBackground::earlier_frames() const {
  return std::max(0, static_cast<int>(impl_->frames.size()) - 1);
}
bool TemporalBackground::ready() const { return earlier_frames() >= 3; }
void TemporalBackground::clear() { impl_->frames.clear(); }

namespace {

// patch(x) = frame(x + window.tl() - shift), bicubic; the cost scales with the window only.
void sample_shifted(const cv::Mat& frame, const cv::Rect& window, const Eigen::Vector2d& shift,
                    cv::Mat& patch8, cv::Mat& patch) {
  const cv::Matx23d M(1, 0, window.x - shift.x(), 0, 1, window.y - shift.y());
  cv::warpAffine(frame, patch8, M, window.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  patch8.convertTo(patch, CV_32F);
}

}  // namespace

bool TemporalBackground::Impl::background_for(const cv::Rect& window, cv::Mat& background) const {
  if (frames.size() < 4) return false;
  const cv::Mat& newest = frames.back().frame;
  newest(window).convertTo(current_f, CV_32F);
  if (params.refine && (hann.size() != window.size())) cv::createHanningWindow(hann, window.size(), CV_32F);
  const int n_earlier = static_cast<int>(frames.size()) - 1;
  registered.resize(static_cast<std::size_t>(n_earlier));
  int used = 0;
  for (int j = 0; j < n_earlier; ++j) {
    const Stored& s = frames[static_cast<std::size_t>(j)];
    // The scene at x in the newest frame was at x - offset in frame j.
    Eigen::Vector2d shift = s.offset_px;
    const cv::Rect source(window.x - static_cast<int>(std::lround(shift.x())),
                          window.y - static_cast<int>(std::lround(shift.y())), window.width, window.height);
    // Most of the window must have been in view.
    if ((source & cv::Rect(0, 0, s.frame.cols, s.frame.rows)).area() < 0.75 * window.area()) continue;
    sample_shifted(s.frame, window, shift, shift_probe, patch);
    if (params.refine) {
      // phaseCorrelate(a, b) returns the shift of b relative to a.
      const cv::Point2d r = cv::phaseCorrelate(current_f, patch, hann);
      if (std::isfinite(r.x) && std::isfinite(r.y) && std::hypot(r.x, r.y) <= params.max_refinement_px) {
        shift += Eigen::Vector2d(-r.x, -r.y);
        sample_shifted(s.frame, window, shift, shift_probe, patch);
      }
    }
    patch.copyTo(registered[static_cast<std::size_t>(used++)]);
  }
  if (used < 3) return false;
  background.create(window.size(), CV_32F);
  float values[16];
  const int rows = window.height, cols = window.width;
  for (int y = 0; y < rows; ++y) {
    float* out = background.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      for (int k = 0; k < used; ++k) values[k] = registered[static_cast<std::size_t>(k)].ptr<float>(y)[x];
      std::sort(values, values + used);
      out[x] = (used % 2 == 1) ? values[used / 2] : 0.5f * (values[used / 2 - 1] + values[used / 2]);
    }
  }
  return true;
}

}  // namespace coopnav::vision
