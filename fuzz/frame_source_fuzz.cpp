// Image and video decoding through the frame sources (OpenCV's codecs behind them): the first byte
// picks the container (png, jpg, pgm, tif, bmp in an image folder; avi as a video), the rest is the
// file. Every frame that comes out must be a consistent mono8 image.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>

#include "coopnav/vision/frame_source.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
  if (size < 1) return 0;
  static const char* const kExtensions[] = {"png", "jpg", "pgm", "tif", "bmp", "avi"};
  const int pick = data[0] % 6;
  const std::span<const std::uint8_t> file(data + 1, size - 1);
  std::unique_ptr<vision::FrameSource> source;
  const std::filesystem::path folder = fuzz::scratch_dir() / "frames";
  if (pick == 5) {
    source = vision::make_video_source(fuzz::write_scratch("input.avi", file), 1'000'000'000, 100'000'000);
  } else {
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder);
    const std::string name = std::string("frames/1000000000.") + kExtensions[pick];
    fuzz::write_scratch(name, file);
    source = vision::make_image_folder_source(folder.string(), 0, 100'000'000);
  }
  for (int k = 0; k < 4; ++k) {
    const auto frame = source->next();
    if (!frame) break;
    if (!frame->image.consistent() || frame->image.format != vision::PixelFormat::mono8) std::abort();
  }
  return 0;
}
