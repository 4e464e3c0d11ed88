// A frame's pixels, owned, row-major and tightly packed. Kept free of OpenCV types so that the
// public headers do not leak them; the library wraps the buffer without copying.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace coopnav::vision {

enum class PixelFormat { mono8, mono16, bgr8, float32 };

constexpr int bytes_per_pixel(PixelFormat f) {
  return f == PixelFormat::mono8 ? 1 : f == PixelFormat::mono16 ? 2 : f == PixelFormat::bgr8 ? 3 : 4;
}
const char* to_string(PixelFormat f);

struct Image {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::mono8;
  std::vector<std::uint8_t> data;  // height * width * bytes_per_pixel(format)

  Image() = default;
  Image(int w, int h, PixelFormat f)
      : width(w),
        height(h),
        format(f),
        data(static_cast<std::size_t>(w > 0 && h > 0 ? w : 0) * static_cast<std::size_t>(h > 0 ? h : 0) *
             bytes_per_pixel(f)) {}

  bool empty() const { return width <= 0 || height <= 0 || data.empty(); }
  // Size and buffer agree.
  bool consistent() const {
    return width > 0 && height > 0 &&
           data.size() ==
               static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * bytes_per_pixel(format);
  }
  std::uint8_t* row(int y) {
    return data.data() + static_cast<std::size_t>(y) * width * bytes_per_pixel(format);
  }
  const std::uint8_t* row(int y) const {
    return data.data() + static_cast<std::size_t>(y) * width * bytes_per_pixel(format);
  }
};

}  // namespace coopnav::vision
