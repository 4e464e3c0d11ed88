#include "coopnav/services/record/raw_subscription.hpp"

#include <stdexcept>

#include "coopnav/bus/subscription.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/cdgnss_baseline.pb.h"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_fix.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"
#include "coopnav/v1/imu.pb.h"
#include "coopnav/v1/mag.pb.h"
#include "coopnav/v1/nav_state.pb.h"
#include "coopnav/v1/sim_truth.pb.h"
#include "coopnav/v1/vehicle_status.pb.h"
#include "coopnav/v1/vision_los.pb.h"

namespace coopnav::record {
namespace {

template <class Msg>
struct TypedSubscription final : RawSubscription {
  TypedSubscription(const bus::Bus& bus, std::size_t topic, std::function<void(RawSample&&)> f)
      : sub(bus, bus::topic_table()[topic].name,
            [&bus, topic, f = std::move(f)](const Msg& m, const bus::SampleMeta& meta) {
              f(RawSample{topic, meta.vehicle, meta.subject, meta.seq, bus.now_gps_ns(), meta.stamp_ns,
                          m.SerializeAsString()});
            }) {}
  bus::Subscription<Msg> sub;
};

}  // namespace

std::unique_ptr<RawSubscription> subscribe_raw(const bus::Bus& bus, std::size_t topic,
                                               std::function<void(RawSample&&)> on_sample) {
  const std::string_view type = bus::topic_table()[topic].message_type;
  auto make = [&]<class Msg>(Msg*) -> std::unique_ptr<RawSubscription> {
    if (type != Msg::descriptor()->full_name()) return nullptr;
    return std::make_unique<TypedSubscription<Msg>>(bus, topic, on_sample);
  };
  std::unique_ptr<RawSubscription> s;
  const auto try_all = [&](auto*... types) { (void)((s = make(types)) || ...); };
  try_all(static_cast<v1::ImuSample*>(nullptr), static_cast<v1::MagSample*>(nullptr),
          static_cast<v1::GnssRawEpoch*>(nullptr), static_cast<v1::GnssEphemeris*>(nullptr),
          static_cast<v1::GnssFix*>(nullptr), static_cast<v1::CdgnssBaseline*>(nullptr),
          static_cast<v1::VisionLos*>(nullptr), static_cast<v1::NavState*>(nullptr),
          static_cast<v1::VehicleStatus*>(nullptr), static_cast<v1::SimTruth*>(nullptr));
  if (!s) throw std::logic_error("no message type for " + std::string(type));
  return s;
}

}  // namespace coopnav::record
