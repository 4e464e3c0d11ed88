#include "coopnav/services/record/schemas.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>

#include <set>
#include <stdexcept>

// Every coopnav.v1 message is linked in through these, so the generated pool knows them.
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
#include "foxglove/FrameTransform.pb.h"
#include "foxglove/LocationFix.pb.h"

namespace coopnav::record {
namespace {

namespace pb = google::protobuf;

// Depth first, dependencies before the files that import them (the order protoc's
// --include_imports gives).
void add_file(const pb::FileDescriptor* f, std::set<std::string>& seen, pb::FileDescriptorSet& set) {
  if (!seen.insert(f->name()).second) return;
  for (int i = 0; i < f->dependency_count(); ++i) add_file(f->dependency(i), seen, set);
  pb::FileDescriptorProto* p = set.add_file();
  f->CopyTo(p);
  f->CopyJsonNameTo(p);  // as protoc writes them
}

// Touches each message's descriptor so that its file is in the generated pool.
void link_messages() {
  static const bool linked = [] {
    (void)v1::CdgnssBaseline::descriptor();
    (void)v1::GnssEphemeris::descriptor();
    (void)v1::GnssFix::descriptor();
    (void)v1::GnssRawEpoch::descriptor();
    (void)v1::ImuSample::descriptor();
    (void)v1::MagSample::descriptor();
    (void)v1::NavState::descriptor();
    (void)v1::SimTruth::descriptor();
    (void)v1::VehicleStatus::descriptor();
    (void)v1::VisionLos::descriptor();
    (void)foxglove::LocationFix::descriptor();
    (void)foxglove::FrameTransform::descriptor();
    return true;
  }();
  (void)linked;
}

}  // namespace

std::string file_descriptor_set(std::string_view message_type) {
  link_messages();
  const pb::Descriptor* d =
      pb::DescriptorPool::generated_pool()->FindMessageTypeByName(std::string(message_type));
  if (d == nullptr) throw std::invalid_argument("no Protobuf message '" + std::string(message_type) + "'");
  pb::FileDescriptorSet set;
  std::set<std::string> seen;
  add_file(d->file(), seen, set);
  return set.SerializeAsString();
}

}  // namespace coopnav::record
