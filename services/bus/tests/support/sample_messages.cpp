#include "sample_messages.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/reflection.h>
#include <google/protobuf/util/message_differencer.h>

#include <stdexcept>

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

namespace coopnav::bus::testing {
namespace {

using google::protobuf::FieldDescriptor;

void fill(google::protobuf::Message& m, std::uint64_t& state, int repeat, int depth) {
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  auto next = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return state >> 11;
  };
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (const auto* oneof = f->containing_oneof(); oneof != nullptr && f != oneof->field(0)) continue;
    const int n = f->is_repeated() ? repeat : 1;
    for (int k = 0; k < n; ++k) {
      const std::uint64_t v = next();
      const double x = static_cast<double>(v % 1000003) * 1.25e-3 - 600.0;
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          f->is_repeated() ? r->AddDouble(&m, f, x) : r->SetDouble(&m, f, x);
          break;
        case FieldDescriptor::CPPTYPE_FLOAT:
          f->is_repeated() ? r->AddFloat(&m, f, static_cast<float>(x))
                           : r->SetFloat(&m, f, static_cast<float>(x));
          break;
        case FieldDescriptor::CPPTYPE_INT32:
          f->is_repeated() ? r->AddInt32(&m, f, static_cast<std::int32_t>(v % 200) - 100)
                           : r->SetInt32(&m, f, static_cast<std::int32_t>(v % 200) - 100);
          break;
        case FieldDescriptor::CPPTYPE_INT64:
          f->is_repeated() ? r->AddInt64(&m, f, static_cast<std::int64_t>(v))
                           : r->SetInt64(&m, f, static_cast<std::int64_t>(v));
          break;
        case FieldDescriptor::CPPTYPE_UINT32:
          f->is_repeated() ? r->AddUInt32(&m, f, static_cast<std::uint32_t>(v % 100000))
                           : r->SetUInt32(&m, f, static_cast<std::uint32_t>(v % 100000));
          break;
        case FieldDescriptor::CPPTYPE_UINT64:
          f->is_repeated() ? r->AddUInt64(&m, f, v) : r->SetUInt64(&m, f, v);
          break;
        case FieldDescriptor::CPPTYPE_BOOL:
          f->is_repeated() ? r->AddBool(&m, f, true) : r->SetBool(&m, f, true);
          break;
        case FieldDescriptor::CPPTYPE_ENUM: {
          const auto* e = f->enum_type();
          const int value =
              e->value(1 + static_cast<int>(v % static_cast<std::uint64_t>(e->value_count() - 1)))->number();
          f->is_repeated() ? r->AddEnumValue(&m, f, value) : r->SetEnumValue(&m, f, value);
          break;
        }
        case FieldDescriptor::CPPTYPE_STRING: {
          const std::string s = std::string(f->name()) + "-" + std::to_string(v % 997);
          f->is_repeated() ? r->AddString(&m, f, s) : r->SetString(&m, f, s);
          break;
        }
        case FieldDescriptor::CPPTYPE_MESSAGE:
          if (depth < 6)
            fill(f->is_repeated() ? *r->AddMessage(&m, f) : *r->MutableMessage(&m, f), state, repeat,
                 depth + 1);
          break;
      }
    }
  }
}

}  // namespace

void fill_all_fields(google::protobuf::Message& m, std::uint64_t seed, int repeat) {
  std::uint64_t state = seed * 2654435761ULL + 12345;
  fill(m, state, repeat, 0);
}

std::unique_ptr<google::protobuf::Message> sample_for_topic(std::string_view topic, std::uint64_t seed,
                                                            std::int64_t stamp_ns) {
  const TopicSpec& spec = find_topic(topic);
  // Reference every generated type so that the generated pool holds them.
  static const google::protobuf::Message* const kPrototypes[] = {
      &v1::ImuSample::default_instance(),     &v1::MagSample::default_instance(),
      &v1::GnssRawEpoch::default_instance(),  &v1::GnssEphemeris::default_instance(),
      &v1::GnssFix::default_instance(),       &v1::CdgnssBaseline::default_instance(),
      &v1::VisionLos::default_instance(),     &v1::NavState::default_instance(),
      &v1::VehicleStatus::default_instance(), &v1::SimTruth::default_instance()};
  for (const google::protobuf::Message* p : kPrototypes) {
    if (p->GetDescriptor()->full_name() != spec.message_type) continue;
    std::unique_ptr<google::protobuf::Message> m(p->New());
    fill_all_fields(*m, seed);
    const auto* header_field = m->GetDescriptor()->FindFieldByName("header");
    auto* header = static_cast<v1::Header*>(m->GetReflection()->MutableMessage(m.get(), header_field));
    header->set_t_gps_ns(stamp_ns);
    return m;
  }
  throw std::invalid_argument("no message type for topic " + std::string(topic));
}

void fill_raw_epoch(google::protobuf::Message& message, int satellites, int signals, std::int64_t stamp_ns) {
  auto& epoch = dynamic_cast<v1::GnssRawEpoch&>(message);
  epoch.Clear();
  epoch.mutable_header()->set_t_gps_ns(stamp_ns);
  epoch.set_receiver_index(1);
  epoch.set_receiver_model("u-blox ZED-F9P");
  for (int s = 0; s < satellites; ++s) {
    auto* sat = epoch.add_satellites();
    sat->mutable_satellite()->set_constellation(s % 2 == 0 ? v1::CONSTELLATION_GPS
                                                           : v1::CONSTELLATION_GALILEO);
    sat->mutable_satellite()->set_prn(static_cast<std::uint32_t>(1 + s));
    for (int k = 0; k < signals; ++k) {
      auto* sig = sat->add_signals();
      sig->set_rtklib_code(k == 0 ? 1 : 14);
      sig->set_rinex_code(k == 0 ? "1C" : "2L");
      sig->set_frequency_slot(static_cast<std::uint32_t>(k));
      sig->set_pseudorange_m(2.1e7 + 1234.567 * s + k);
      sig->set_carrier_phase_cycles(1.1e8 + 98.765 * s + k);
      sig->set_doppler_hz(-1234.5 + s);
      sig->set_cn0_dbhz(42.25);
      sig->set_lock_time_s(12.5);
      sig->set_pseudorange_sigma_m(0.3);
      sig->set_carrier_phase_sigma_cycles(0.004);
      sig->set_doppler_sigma_hz(0.05);
    }
  }
}

std::string difference(const google::protobuf::Message& a, const google::protobuf::Message& b) {
  std::string out;
  google::protobuf::util::MessageDifferencer d;
  d.ReportDifferencesToString(&out);
  return d.Compare(a, b) ? std::string() : (out.empty() ? std::string("messages differ") : out);
}

}  // namespace coopnav::bus::testing
