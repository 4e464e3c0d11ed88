// The vision node fed cdgnss/baseline and nav/state messages as the fuzzer writes them; after each
// record a blank frame of the association time before is searched, so that crafted attitudes and
// baselines reach the search windows.
#include <cstdint>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/vision/core.hpp"
#include "coopnav/services/vision/node.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "message_feed.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
  bus::StepClock clock(fuzz::kStart_ns);
  fuzz::MessageFeed feed(clock);
  feed.add_topic<v1::CdgnssBaseline>(bus::topic::cdgnss_baseline);
  feed.add_topic<v1::NavState>(bus::topic::nav_state);
  vision_service::Config config;
  config.camera.fx_px = config.camera.fy_px = 1000.0;
  config.camera.cx_px = config.camera.cy_px = 79.5;
  config.camera.width_px = config.camera.height_px = 160;
  config.association_wait_ns = 200'000'000;
  vision_service::Core core(config, clock.source());
  {
    bus::Bus own(bus::inproc::options("chief", clock, fuzz::kDomain));
    vision_service::Node node(own, core);
    std::int64_t index = 0;
    feed.run({data, size}, [&](std::int64_t now) {
      vision_service::FrameInput frame;
      frame.image = vision::Image(160, 160, vision::PixelFormat::mono8);
      frame.t_gps_ns = now - config.association_wait_ns;
      frame.index = index++;
      node.process(frame);
    });
  }
  return 0;
}
