// vision_service_make_frames CALIBRATION DIR N: N rendered sky frames (a deputy 60 m ahead) at the
// calibration's resolution, as DIR/frame_K.png: an image folder for `coopnav vision --frames`.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "coopnav/vision/calibration_io.hpp"
#include "coopnav/vision/frame_source.hpp"
#include "coopnav/vision/renderer.hpp"

int main(int argc, char** argv) {
  using namespace coopnav::vision;
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s CALIBRATION DIR N\n", argv[0]);
    return 2;
  }
  try {
    const CameraModel cam = read_calibration(argv[1]);
    std::filesystem::create_directories(argv[2]);
    RendererParams p;
    p.cloud_cover = 0.3;
    const FrameRenderer renderer(cam, p);
    RenderDeputy d;
    d.r_cd_cv_m = {1.0, -0.5, 60.0};
    for (int k = 0; k < std::stoi(argv[3]); ++k) {
      std::string err;
      const std::string path =
          (std::filesystem::path(argv[2]) / ("frame_" + std::to_string(k) + ".png")).string();
      if (!write_image(path, renderer.render(k, {d}).image, &err)) throw std::runtime_error(err);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
