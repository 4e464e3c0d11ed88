// The chief's CDGNSS node (RTKLIB's relative positioning per deputy behind it) fed gnss/raw and
// gnss/ephemeris messages as the fuzzer writes them (topics 0, 1), and the chief's own receiver
// epochs (topic 2: a GnssRawEpoch through services::from_message, as the gnss command hands them
// over), so that deputies' epochs pair with the chief's and reach RTKLIB.
#include <cstdint>

#include "coopnav/bus/topics.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/services/gnss/cdgnss_core.hpp"
#include "coopnav/services/gnss/cdgnss_node.hpp"
#include "coopnav/services/raw_messages.hpp"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "message_feed.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
  bus::StepClock clock(fuzz::kStart_ns);
  fuzz::MessageFeed feed(clock);
  feed.add_topic<v1::GnssRawEpoch>(bus::topic::gnss_raw);
  feed.add_topic<v1::GnssEphemeris>(bus::topic::gnss_ephemeris);
  gnss_service::CdgnssNode* chief = nullptr;
  feed.add_direct([&](int, const std::string&, std::span<const std::uint8_t> b) {
    v1::GnssRawEpoch m;
    if (chief == nullptr || b.size() > 0xFFFF || !m.ParseFromArray(b.data(), static_cast<int>(b.size())))
      return;
    services::RawRejects rejects;
    std::string why;
    if (const auto e = services::from_message(m, rejects, &why)) chief->own_epoch(*e);
  });
  gnss::NavigationData nav = gnss::make_nominal_constellation(fuzz::kStart_ns, 2.0);
  gnss_service::CdgnssConfig config;
  config.chief = "chief";
  config.engine.frequencies = 1;
  config.max_deputies = 2;
  config.stale_after_ns = 2'000'000'000;
  gnss_service::CdgnssCore core(nav, config);
  {
    bus::Bus own(bus::inproc::options("chief", clock, fuzz::kDomain));
    gnss_service::CdgnssNodeOptions options;
    options.take_ephemerides = true;
    gnss_service::CdgnssNode node(own, core, options);
    chief = &node;
    feed.run({data, size}, [&](std::int64_t now) { node.poll(now); });
  }
  return 0;
}
