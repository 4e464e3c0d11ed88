#include "coopnav/vision/frame_source.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cv_image.hpp"

namespace coopnav::vision {
namespace {

const std::string kEnd = "end of stream";

// Any OpenCV image to mono8; empty Image for an unsupported type.
Image to_mono8(const cv::Mat& m) {
  cv::Mat gray;
  if (m.empty()) return {};
  if (m.channels() == 3) {
    cv::cvtColor(m, gray, cv::COLOR_BGR2GRAY);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, gray, cv::COLOR_BGRA2GRAY);
  } else if (m.channels() == 1) {
    gray = m;
  } else {
    return {};
  }
  if (gray.depth() == CV_16U) gray.convertTo(gray, CV_8U, 1.0 / 256.0);
  if (gray.depth() != CV_8U) return {};
  return image_from_mat(gray);
}

class RendererSource final : public FrameSource {
 public:
  RendererSource(FrameRenderer r, std::int64_t t0, std::int64_t period, std::int64_t count,
                 std::function<RenderedScene(std::int64_t)> scene)
      : renderer_(std::move(r)), t0_(t0), period_(period), count_(count), scene_(std::move(scene)) {}
  std::optional<Frame> next() override {
    if (index_ >= count_) {
      error_ = kEnd;
      return std::nullopt;
    }
    const RenderedScene s = scene_ ? scene_(index_) : RenderedScene{};
    RenderedFrame rendered = renderer_.render(index_, s.deputies, s.ground_offset_px);
    Frame f;
    f.image = std::move(rendered.image);
    f.truth = std::move(rendered.truth);
    f.index = index_;
    f.t_gps_ns = t0_ + index_ * period_;
    ++index_;
    return f;
  }
  const std::string& error() const override { return error_; }

 private:
  FrameRenderer renderer_;
  std::int64_t t0_, period_, count_, index_ = 0;
  std::function<RenderedScene(std::int64_t)> scene_;
  std::string error_;
};

class CaptureSource final : public FrameSource {
 public:
  CaptureSource(std::unique_ptr<cv::VideoCapture> cap, std::string what, std::int64_t t0, std::int64_t period,
                std::function<std::int64_t()> clock)
      : cap_(std::move(cap)), t0_(t0), period_(period), clock_(std::move(clock)) {
    if (!cap_->isOpened()) error_ = "cannot open " + what;
  }
  std::optional<Frame> next() override {
    if (!error_.empty()) return std::nullopt;
    cv::Mat m;
    if (!cap_->read(m) || m.empty()) {
      error_ = kEnd;
      return std::nullopt;
    }
    Frame f;
    f.index = index_++;
    if (clock_) {
      f.t_gps_ns = clock_();
    } else {
      // Position of the frame just read (OpenCV reports the position after it for some backends,
      // so take the index-based stamp whenever it does not advance monotonically).
      const double pos_ms = cap_->get(cv::CAP_PROP_POS_MSEC);
      const std::int64_t by_index = t0_ + f.index * period_;
      std::int64_t t = std::isfinite(pos_ms) && pos_ms > 0.0 ? t0_ + std::llround(pos_ms * 1e6) : by_index;
      if (f.index > 0 && t <= last_t_) t = by_index > last_t_ ? by_index : last_t_ + 1;
      f.t_gps_ns = t;
    }
    last_t_ = f.t_gps_ns;
    f.image = to_mono8(m);
    if (f.image.empty()) {
      error_ = "unsupported pixel type in stream";
      return std::nullopt;
    }
    return f;
  }
  const std::string& error() const override { return error_; }

 private:
  std::unique_ptr<cv::VideoCapture> cap_;
  std::int64_t t0_, period_, index_ = 0, last_t_ = 0;
  std::function<std::int64_t()> clock_;
  std::string error_;
};

class FolderSource final : public FrameSource {
 public:
  FolderSource(const std::string& dir, std::int64_t t0, std::int64_t period) : t0_(t0), period_(period) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      error_ = "not a directory: " + dir;
      return;
    }
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" ||
          ext == ".pgm" || ext == ".bmp")
        files_.push_back(e.path());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) error_ = "no images in " + dir;
  }
  std::optional<Frame> next() override {
    while (error_.empty() && index_ < static_cast<std::int64_t>(files_.size())) {
      const auto& path = files_[static_cast<std::size_t>(index_)];
      Frame f;
      f.index = index_++;
      const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      f.image = to_mono8(m);
      f.name = path.filename().string();
      if (f.image.empty()) {
        ++rejected_;
        last_rejected_ = path.string();
        continue;  // unreadable file: skipped, counted
      }
      const std::string stem = path.stem().string();
      std::int64_t t = 0;
      const auto [p, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), t);
      f.t_gps_ns = (ec == std::errc() && p == stem.data() + stem.size()) ? t : t0_ + f.index * period_;
      return f;
    }
    if (error_.empty())
      error_ = rejected_ > 0 ? kEnd + " (" + std::to_string(rejected_) + " unreadable files, last " +
                                   last_rejected_ + ")"
                             : kEnd;
    return std::nullopt;
  }
  const std::string& error() const override { return error_; }

 private:
  std::vector<std::filesystem::path> files_;
  std::int64_t t0_, period_, index_ = 0;
  int rejected_ = 0;
  std::string last_rejected_, error_;
};

}  // namespace

std::unique_ptr<FrameSource> make_renderer_source(FrameRenderer renderer, std::int64_t t0,
                                                  std::int64_t period, std::int64_t count,
                                                  std::function<RenderedScene(std::int64_t)> scene) {
  return std::make_unique<RendererSource>(std::move(renderer), t0, period, count, std::move(scene));
}

std::unique_ptr<FrameSource> make_video_source(const std::string& path, std::int64_t t0,
                                               std::int64_t period) {
  return std::make_unique<CaptureSource>(std::make_unique<cv::VideoCapture>(path), "video " + path, t0,
                                         period, nullptr);
}

std::unique_ptr<FrameSource> make_image_folder_source(const std::string& dir, std::int64_t t0,
                                                      std::int64_t period) {
  return std::make_unique<FolderSource>(dir, t0, period);
}

bool write_image(const std::string& path, const Image& image, std::string* error) {
  if (!image.consistent() || image.format != PixelFormat::mono8) {
    if (error) *error = "not a consistent mono8 image";
    return false;
  }
  try {
    if (cv::imwrite(path, as_mat(image))) return true;
    if (error) *error = "cannot write " + path;
  } catch (const cv::Exception& e) {
    if (error) *error = "cannot write " + path + ": " + e.what();
  }
  return false;
}

std::unique_ptr<FrameSource> make_camera_source(int device, std::function<std::int64_t()> clock) {
  auto cap = std::make_unique<cv::VideoCapture>();
  if (device >= 0 && std::filesystem::exists("/dev/video" + std::to_string(device)))
    cap->open(device, cv::CAP_V4L2);
  return std::make_unique<CaptureSource>(
      std::move(cap), "camera device " + std::to_string(device), 0, 0,
      clock ? std::move(clock) : std::function<std::int64_t()>([] { return std::int64_t{0}; }));
}

}  // namespace coopnav::vision
