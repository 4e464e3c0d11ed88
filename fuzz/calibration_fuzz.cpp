// The camera calibration readers (OpenCV FileStorage YAML, ROS camera_info, Kalibr camchain): the
// first byte picks the reader (or the format detection), the rest is the file.
#include <cstdint>
#include <exception>
#include <span>

#include "coopnav/vision/calibration_io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav::vision;
  if (size < 1) return 0;
  const std::string path = coopnav::fuzz::write_scratch("calibration.yaml", std::span(data + 1, size - 1));
  try {
    switch (data[0] & 3) {
      case 0:
        (void)read_opencv_calibration(path);
        break;
      case 1:
        (void)read_ros_camera_info(path);
        break;
      case 2:
        (void)read_kalibr_camchain(path, (data[0] & 4) ? "cam1" : "cam0");
        break;
      default:
        (void)read_calibration(path);
        break;
    }
  } catch (const std::exception&) {
  }
  return 0;
}
