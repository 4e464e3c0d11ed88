// The estimator's node (the chief's filter) fed imu, mag, gnss/raw, cdgnss/baseline, vision/los,
// gnss/fix and gnss/ephemeris messages as the fuzzer writes them.
#include <cstdint>

#include "coopnav/bus/topics.hpp"
#include "coopnav/services/estimator/core.hpp"
#include "coopnav/services/estimator/node.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/vision_los.pb.h"
#include "message_feed.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
  bus::StepClock clock(fuzz::kStart_ns);
  fuzz::MessageFeed feed(clock);
  feed.add_topic<v1::ImuSample>(bus::topic::imu);
  feed.add_topic<v1::MagSample>(bus::topic::mag);
  feed.add_topic<v1::GnssRawEpoch>(bus::topic::gnss_raw);
  feed.add_topic<v1::CdgnssBaseline>(bus::topic::cdgnss_baseline);
  feed.add_topic<v1::VisionLos>(bus::topic::vision_los);
  feed.add_topic<v1::GnssFix>(bus::topic::gnss_fix);
  feed.add_topic<v1::GnssEphemeris>(bus::topic::gnss_ephemeris);
  estimator_service::CoreConfig config;
  config.vehicle = "chief";
  config.align.window_s = 0.5;
  config.align.coop_wait_s = 0.0;
  estimator_service::EstimatorCore core(config);
  {
    bus::Bus own(bus::inproc::options("chief", clock, fuzz::kDomain));
    estimator_service::EstimatorNode node(own, core);
    feed.run({data, size}, [&](std::int64_t now) { node.poll(now); });
  }
  return 0;
}
