#include "coopnav/vision/frame_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "vision_test_support.hpp"

namespace coopnav::vision {
namespace {

class FrameSources : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = std::filesystem::temp_directory_path() /
                               ("coopnav_frames_" + std::to_string(::getpid()) + "_" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
};

TEST_F(FrameSources, RendererStampsAndTruth) {
  const CameraModel cam = testing::window_camera(160, 120);
  auto src = make_renderer_source(FrameRenderer(cam, RendererParams{}), 1000, 50, 3, [&](std::int64_t k) {
    return RenderedScene{{{1, testing::deputy_at(cam, {40.0 + 10.0 * k, 60.0}, 8.0), 0.65, 0.0, 0.6}}, {}};
  });
  for (int k = 0; k < 3; ++k) {
    const auto f = src->next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->t_gps_ns, 1000 + 50 * k);
    EXPECT_EQ(f->image.width, 160);
    ASSERT_EQ(f->truth.size(), 1u);
    EXPECT_NEAR(f->truth[0].pixel_px.x(), 40.0 + 10.0 * k, 1e-9);
  }
  EXPECT_FALSE(src->next().has_value());
  EXPECT_EQ(src->error(), "end of stream");
}

TEST_F(FrameSources, ImageFolderInNameOrderWithStampsFromNames) {
  cv::Mat a(60, 80, CV_8UC3, cv::Scalar(10, 20, 30)), b(60, 80, CV_16UC1, cv::Scalar(51200));
  cv::imwrite((dir_ / "1400000000000000000.png").string(), a);
  cv::imwrite((dir_ / "1400000000033333333.png").string(), b);
  std::ofstream(dir_ / "1400000000066666666.png") << "not a png";
  auto src = make_image_folder_source(dir_.string(), 0, 1);
  const auto f0 = src->next(), f1 = src->next();
  ASSERT_TRUE(f0 && f1);
  EXPECT_EQ(f0->t_gps_ns, 1400000000000000000LL);
  EXPECT_EQ(f1->t_gps_ns, 1400000000033333333LL);
  EXPECT_EQ(f0->image.format, PixelFormat::mono8);
  EXPECT_EQ(f1->image.row(0)[0], 200);  // 16-bit scaled to 8
  EXPECT_FALSE(src->next().has_value());
  EXPECT_NE(src->error().find("1 unreadable"), std::string::npos) << src->error();
  EXPECT_NE(make_image_folder_source((dir_ / "absent").string(), 0, 1)->error(), "");
}

TEST_F(FrameSources, VideoFileFramesAreStamped) {
  const std::string path = (dir_ / "clip.avi").string();
  {
    cv::VideoWriter w(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(64, 48), true);
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < 5; ++k) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * k, 40 * k, 40 * k)));
  }
  auto src = make_video_source(path, 5'000'000'000LL, 40'000'000LL);
  std::int64_t last = 0;
  int n = 0;
  while (auto f = src->next()) {
    EXPECT_EQ(f->image.width, 64);
    EXPECT_GT(f->t_gps_ns, last);
    EXPECT_GE(f->t_gps_ns, 5'000'000'000LL);
    last = f->t_gps_ns;
    ++n;
  }
  EXPECT_EQ(n, 5);
  EXPECT_EQ(src->error(), "end of stream");
  EXPECT_NE(make_video_source((dir_ / "none.avi").string(), 0, 1)->error(), "");
}

TEST_F(FrameSources, MissingCameraDeviceIsAnError) {
  auto src = make_camera_source(97, [] { return std::int64_t{42}; });
  EXPECT_FALSE(src->next().has_value());
  EXPECT_NE(src->error().find("camera device 97"), std::string::npos);
}

}  // namespace
}  // namespace coopnav::vision
