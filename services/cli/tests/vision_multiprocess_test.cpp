// The vision service across processes: the chief's sensors, GNSS (with the CDGNSS engine),
// estimator and vision services and one deputy's GNSS, each its own process. vision/los must come
// from detections in rendered frames: the vision service searches each frame where the deputy's
// cdgnss/baseline and the chief's nav/state put it, and the estimator fuses what it publishes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <regex>
#include <string>
#include <thread>

#include "coopnav/testing/processes.hpp"

namespace {

using namespace std::chrono_literals;
using coopnav::testing::ChildProcess;
using coopnav::testing::ProcessGroup;

const std::string kCoopnav = COOPNAV_EXE;
const std::string kScenario = std::string(COOPNAV_SOURCE_DIR) + "/sim/scenarios/paper/mu0_dchi70_r100.yaml";
constexpr double kRate = 4.0;  // simulated seconds per wall second
constexpr double kDuration_s = 40.0;

TEST(VisionMultiProcess, LosComesFromDetectionsAndIsFused) {
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  const int domain = 191;
  const std::int64_t anchor_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count() +
                                 3'000'000'000;
  const std::string clock = "sim:scenario:4:" + std::to_string(anchor_ns);
  auto service = [&](const std::string& name, const std::string& vehicle,
                     std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{kCoopnav,     name,
                                  "--vehicle",  vehicle,
                                  "--domain",   std::to_string(domain),
                                  "--dds",      "cyclone",
                                  "--scenario", kScenario,
                                  "--clock",    clock,
                                  "--duration", std::to_string(kDuration_s)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  ProcessGroup group;
  auto& sensors = group.start(service("sensors", "chief"), "chief/sensors");
  auto& gnss = group.start(service("gnss", "chief", {"--cdgnss"}), "chief/gnss");
  auto& vision = group.start(service("vision", "chief"), "chief/vision");
  auto& estimator = group.start(service("estimator", "chief"), "chief/estimator");
  auto& deputy = group.start(service("gnss", "deputy1"), "deputy1/gnss");
  const auto wall_left = std::chrono::seconds(static_cast<int>(kDuration_s / kRate) + 40);
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy})
    EXPECT_EQ(p->wait_exit(wall_left), 0) << group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << group.report();

  ASSERT_TRUE(vision.wait_for_line("LOS from rendered frames (detector)", 1s)) << vision.output();
  // "vision: chief done: deputy1 N LOS ...; camera: F frames, D detected, pixel error RMS R px"
  const std::regex done(
      R"(deputy1 (\d+) LOS.*camera: (\d+) frames, (\d+) detected, pixel error RMS ([0-9.]+) px)");
  std::smatch m;
  const std::string out = vision.output();
  ASSERT_TRUE(std::regex_search(out, m, done)) << out;
  const int published = std::stoi(m[1]), frames = std::stoi(m[2]), detected = std::stoi(m[3]);
  const double rms_px = std::stod(m[4]);
  EXPECT_GE(frames, 20) << out;            // 1 Hz epochs with a baseline and a nav/state
  EXPECT_GE(detected, frames - 2) << out;  // the deputy is found in (nearly) every frame
  EXPECT_EQ(published, detected) << out;   // what is published is what was detected
  EXPECT_LT(rms_px, 1.0) << out;           // against the rendered truth
  // The estimator fused the detections.
  const std::regex fused(R"(estimator: deputy deputy1 fused (\d+))");
  const std::string est = estimator.output();
  ASSERT_TRUE(std::regex_search(est, m, fused)) << est;
  EXPECT_GE(std::stoi(m[1]), published / 2) << est;
}

// One short live chain (chief sensors, GNSS + CDGNSS engine, vision, estimator; one deputy's GNSS),
// each its own process on `domain`; returns the vision and estimator outputs.
std::pair<std::string, std::string> run_short_chain(int domain,
                                                    const std::vector<std::string>& vision_extra) {
  constexpr double kShort_s = 20.0;
  const std::int64_t anchor_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count() +
                                 2'000'000'000;
  const std::string clock = "sim:scenario:4:" + std::to_string(anchor_ns);
  auto service = [&](const std::string& name, const std::string& vehicle,
                     std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{kCoopnav,     name,
                                  "--vehicle",  vehicle,
                                  "--domain",   std::to_string(domain),
                                  "--dds",      "cyclone",
                                  "--scenario", kScenario,
                                  "--clock",    clock,
                                  "--duration", std::to_string(kShort_s)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  ProcessGroup group;
  auto& sensors = group.start(service("sensors", "chief"), "chief/sensors");
  auto& gnss = group.start(service("gnss", "chief", {"--cdgnss"}), "chief/gnss");
  auto& vision = group.start(service("vision", "chief", vision_extra), "chief/vision");
  auto& estimator = group.start(service("estimator", "chief"), "chief/estimator");
  auto& deputy = group.start(service("gnss", "deputy1"), "deputy1/gnss");
  const auto wall_left = std::chrono::seconds(static_cast<int>(kShort_s / kRate) + 30);
  for (ChildProcess* p : {&sensors, &gnss, &vision, &deputy})
    EXPECT_EQ(p->wait_exit(wall_left), 0) << group.report();
  EXPECT_EQ(estimator.wait_exit(20s), 0) << group.report();
  return std::make_pair(vision.output(), estimator.output());
}

// Real frames: a run records the frames it renders (--record), a second run against a fresh
// live chain takes them from the folder (--frames images:DIR, stamps and head pointing from
// frames.csv) and publishes LOS from detections in those pixels. A corrupt file and a frame of
// the wrong size in the folder are counted and skipped.
TEST(VisionMultiProcess, ImageFolderFramesGiveLosAndBadFilesAreCounted) {
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("coopnav_vision_frames_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  // 1. Record the rendered views.
  const auto [rec_out, rec_est] = run_short_chain(195, {"--record", dir.string()});
  std::smatch m;
  ASSERT_TRUE(std::regex_search(rec_out, m, std::regex(R"(recorded (\d+) frames)"))) << rec_out;
  const int recorded = std::stoi(m[1]);
  ASSERT_GE(recorded, 8) << rec_out;
  // 2. A corrupt file and a frame of the wrong size join them.
  { std::ofstream(dir / "0_corrupt.png") << "not a png"; }
  { std::ofstream(dir / "zz_small.pgm", std::ios::binary) << "P5\n4 4\n255\n" << std::string(16, '\x20'); }
  const auto [out, est] = run_short_chain(196, {"--frames", "images:" + dir.string()});
  std::filesystem::remove_all(dir);
  ASSERT_NE(out.find("LOS from frames images:"), std::string::npos) << out;
  // "deputy1 N LOS ...; camera: F frames, D detected; frames images:DIR: R read, B bad (...), source: end of
  // stream (1 unreadable files, ...), pixel error RMS E px against frames.csv truth (K)"
  const std::regex done(
      R"(deputy1 (\d+) LOS.*camera: (\d+) frames, (\d+) detected; frames images:\S+ (\d+) read, (\d+) bad .*frame is 4x4.*source: end of stream \(1 unreadable files.*pixel error RMS ([0-9.]+) px against frames.csv truth)");
  ASSERT_TRUE(std::regex_search(out, m, done)) << out;
  const int published = std::stoi(m[1]), frames = std::stoi(m[2]), detected = std::stoi(m[3]),
            read = std::stoi(m[4]), bad = std::stoi(m[5]);
  const double rms_px = std::stod(m[6]);
  EXPECT_EQ(read, recorded + 1)
      << out;                // every recorded frame and the small one; the corrupt file is skipped
  EXPECT_EQ(bad, 1) << out;  // the 4x4 frame
  EXPECT_GE(frames, recorded - 2) << out;
  EXPECT_GE(detected, frames - 3) << out;
  EXPECT_EQ(published, detected) << out;
  EXPECT_LT(rms_px, 1.0) << out;  // against the truth the recording run rendered
  ASSERT_TRUE(std::regex_search(est, m, std::regex(R"(estimator: deputy deputy1 fused (\d+))"))) << est;
  EXPECT_GE(std::stoi(m[1]), published / 2) << est;
}

// A video file: the recorded views of a run, written in frames.csv order as a Motion-JPEG AVI
// (lossy, like a real recording) with FILE.csv giving each frame index its stamp and head
// pointing, replayed through --frames video:FILE against a fresh live chain.
TEST(VisionMultiProcess, VideoFileFramesGiveLos) {
  std::string why;
  if (!coopnav::testing::enter_private_network_namespace(&why))
    std::printf("no private network namespace (%s): isolation by domain id only\n", why.c_str());
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("coopnav_vision_video_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto [rec_out, rec_est] = run_short_chain(197, {"--record", (dir / "frames").string()});
  std::smatch m;
  ASSERT_TRUE(std::regex_search(rec_out, m, std::regex(R"(recorded (\d+) frames)"))) << rec_out;
  const int recorded = std::stoi(m[1]);
  ASSERT_GE(recorded, 8) << rec_out;
  const std::string video = (dir / "view.avi").string();
  int written = 0;
  {
    std::ifstream index(dir / "frames" / "frames.csv");
    std::ofstream sidecar(video + ".csv");
    cv::VideoWriter writer;
    std::string line;
    while (std::getline(index, line)) {
      if (line.empty() || line[0] == '#') continue;
      const auto comma = line.find(',');
      const cv::Mat gray =
          cv::imread((dir / "frames" / line.substr(0, comma)).string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(gray.empty()) << line;
      if (!writer.isOpened()) {
        writer.open(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 1.0, gray.size(), false);
        ASSERT_TRUE(writer.isOpened()) << video;
      }
      writer.write(gray);
      sidecar << written++ << line.substr(comma) << "\n";
    }
  }
  ASSERT_EQ(written, recorded);
  const auto [out, est] = run_short_chain(198, {"--frames", "video:" + video});
  std::filesystem::remove_all(dir);
  ASSERT_NE(out.find("LOS from frames video:"), std::string::npos) << out;
  const std::regex done(
      R"(deputy1 (\d+) LOS.*camera: (\d+) frames, (\d+) detected; frames video:\S+ (\d+) read, (\d+) bad.*source: end of stream.*pixel error RMS ([0-9.]+) px against frames.csv truth)");
  ASSERT_TRUE(std::regex_search(out, m, done)) << out;
  const int published = std::stoi(m[1]), frames = std::stoi(m[2]), detected = std::stoi(m[3]),
            read = std::stoi(m[4]), bad = std::stoi(m[5]);
  std::printf(
      "video of %d recorded views (Motion-JPEG): %d frames searched, %d detected, %d LOS, pixel error RMS %s "
      "px\n",
      recorded, frames, detected, published, m[6].str().c_str());
  EXPECT_EQ(read, recorded) << out;
  EXPECT_EQ(bad, 0) << out;
  EXPECT_GE(frames, recorded - 2) << out;
  EXPECT_GE(detected, frames - 3) << out;
  EXPECT_EQ(published, detected) << out;
  EXPECT_LT(std::stod(m[6]), 1.0) << out;  // JPEG compression moves the centroid by a fraction of a pixel
  ASSERT_TRUE(std::regex_search(est, m, std::regex(R"(estimator: deputy deputy1 fused (\d+))"))) << est;
  EXPECT_GE(std::stoi(m[1]), published / 2) << est;
}

}  // namespace
