// PlainEndpoint over the Cyclone DDS C API and the Fast DDS C++ API, with the
// QoS of services/bus (cyclone_backend.cpp, fastdds_backend.cpp) for one topic.
#include "plain_pingpong.hpp"

#include <dds/dds.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <stdexcept>

#include "coopnav.h"             // Cyclone: coopnav_Envelope
#include "coopnavPubSubTypes.h"  // Fast DDS: coopnav::Envelope

namespace coopnav::bench {
namespace {

using bus::QosClass;
using bus::TopicSpec;

// ------------------------------------------------------------------ Cyclone

class CyclonePlain final : public PlainEndpoint {
 public:
  CyclonePlain(int domain, const std::string& xml, const TopicSpec& spec, PlainSampleHandler handler,
               void* context)
      : handler_(handler), context_(context) {
    domain_ = dds_create_domain(static_cast<dds_domainid_t>(domain), xml.c_str());
    if (domain_ < 0) throw std::runtime_error(std::string("dds_create_domain: ") + dds_strretcode(domain_));
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    if (participant_ < 0) throw std::runtime_error("dds_create_participant failed");
    const std::string name(spec.name);
    const dds_entity_t topic =
        dds_create_topic(participant_, &coopnav_Envelope_desc, name.c_str(), nullptr, nullptr);
    dds_qos_t* q = dds_create_qos();
    const bool reliable = spec.qos != QosClass::sensor_stream;
    dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_MSECS(100));
    dds_qset_durability(
        q, spec.qos == QosClass::latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, spec.history_depth);
    dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, bus::kLivelinessLeaseNs);
    if (spec.deadline_ns > 0) dds_qset_deadline(q, spec.deadline_ns);
    dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(q, 1, &xcdr1);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CyclonePlain::on_data);
    reader_ = dds_create_reader(participant_, topic, q, l);
    dds_delete_listener(l);
    dds_qset_writer_data_lifecycle(q, true);
    writer_ = dds_create_writer(participant_, topic, q, nullptr);
    dds_delete_qos(q);
    if (topic < 0 || reader_ < 0 || writer_ < 0) {
      dds_delete(domain_);
      throw std::runtime_error("Cyclone topic/reader/writer creation failed");
    }
  }
  ~CyclonePlain() override { dds_delete(domain_); }

  bool write(const std::string& vehicle, std::uint64_t seq, std::int64_t stamp_ns,
             const std::uint8_t* payload, std::size_t size) override {
    coopnav_Envelope e{};
    e.vehicle = const_cast<char*>(vehicle.c_str());
    e.subject = const_cast<char*>("");
    e.seq = seq;
    e.stamp_ns = stamp_ns;
    e.payload._buffer = const_cast<std::uint8_t*>(payload);
    e.payload._length = static_cast<std::uint32_t>(size);
    e.payload._maximum = static_cast<std::uint32_t>(size);
    e.payload._release = false;
    return dds_write(writer_, &e) == DDS_RETCODE_OK;
  }
  std::size_t matched_readers() const override {
    dds_publication_matched_status_t st{};
    return dds_get_publication_matched_status(writer_, &st) == DDS_RETCODE_OK ? st.current_count : 0;
  }
  std::size_t matched_writers() const override {
    dds_subscription_matched_status_t st{};
    return dds_get_subscription_matched_status(reader_, &st) == DDS_RETCODE_OK ? st.current_count : 0;
  }

 private:
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CyclonePlain*>(arg);
    constexpr int kBatch = 16;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);  // loaned, as in the bus
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const coopnav_Envelope*>(samples[i]);
        self->handler_(self->context_, e->vehicle ? e->vehicle : "", e->seq, e->stamp_ns, e->payload._buffer,
                       e->payload._length);
      }
      dds_return_loan(reader, samples, n);
      if (n < kBatch) return;
    }
  }

  PlainSampleHandler handler_;
  void* context_;
  dds_entity_t domain_ = 0, participant_ = 0, reader_ = 0, writer_ = 0;
};

// ------------------------------------------------------------------ Fast DDS

namespace fdds = eprosima::fastdds::dds;

eprosima::fastrtps::Duration_t to_duration(std::int64_t ns) {
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

template <class Qos>
void apply_bus_qos(Qos& q, const TopicSpec& spec) {
  constexpr std::int32_t kMaxInstances = 4096;  // as the bus
  const bool reliable = spec.qos != QosClass::sensor_stream;
  q.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      spec.qos == QosClass::latched ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = spec.history_depth;
  q.resource_limits().max_instances = kMaxInstances;
  q.resource_limits().max_samples_per_instance = spec.history_depth;
  q.resource_limits().max_samples = kMaxInstances * spec.history_depth;
  q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = to_duration(bus::kLivelinessLeaseNs);
  if (spec.deadline_ns > 0) q.deadline().period = to_duration(spec.deadline_ns);
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

class FastPlain final : public PlainEndpoint, private fdds::DataReaderListener {
 public:
  FastPlain(int domain, const std::string& xml, const TopicSpec& spec, PlainSampleHandler handler,
            void* context)
      : handler_(handler), context_(context), type_(new coopnav::EnvelopePubSubType()) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    // Loaded once per process (the bus may have loaded the same text already).
    fdds::DomainParticipantQos loaded;
    if (factory->get_participant_qos_from_profile("coopnav_participant", loaded) !=
        ReturnCode_t::RETCODE_OK) {
      (void)factory->load_XML_profiles_string(xml.c_str(), xml.size());
    }
    participant_ = factory->create_participant_with_profile(static_cast<fdds::DomainId_t>(domain),
                                                            "coopnav_participant");
    if (participant_ == nullptr) throw std::runtime_error("Fast DDS create_participant_with_profile failed");
    type_.register_type(participant_);
    fdds::Topic* topic =
        participant_->create_topic(std::string(spec.name), type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::Subscriber* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    apply_bus_qos(rq, spec);
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    apply_bus_qos(wq, spec);
    wq.writer_data_lifecycle().autodispose_unregistered_instances = true;
    if (topic != nullptr && pub != nullptr && sub != nullptr) {
      reader_ = sub->create_datareader(topic, rq, this, fdds::StatusMask::all());
      writer_ = pub->create_datawriter(topic, wq, nullptr);
    }
    if (reader_ == nullptr || writer_ == nullptr) {
      cleanup();
      throw std::runtime_error("Fast DDS topic/reader/writer creation failed");
    }
  }
  ~FastPlain() override { cleanup(); }

  bool write(const std::string& vehicle, std::uint64_t seq, std::int64_t stamp_ns,
             const std::uint8_t* payload, std::size_t size) override {
    // The same reuse of one envelope as the bus's FastWriter (whose mutex is left out here).
    envelope_out_.vehicle(vehicle);
    envelope_out_.subject(std::string());
    envelope_out_.seq(seq);
    envelope_out_.stamp_ns(stamp_ns);
    envelope_out_.payload().assign(payload, payload + size);
    return writer_->write(&envelope_out_);
  }
  std::size_t matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    return writer_->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK
               ? static_cast<std::size_t>(st.current_count)
               : 0;
  }
  std::size_t matched_writers() const override {
    fdds::SubscriptionMatchedStatus st;
    return reader_->get_subscription_matched_status(st) == ReturnCode_t::RETCODE_OK
               ? static_cast<std::size_t>(st.current_count)
               : 0;
  }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&envelope_in_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      handler_(context_, envelope_in_.vehicle(), envelope_in_.seq(), envelope_in_.stamp_ns(),
               envelope_in_.payload().data(), envelope_in_.payload().size());
    }
  }
  void cleanup() {
    if (participant_ == nullptr) return;
    if (reader_ != nullptr) reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  PlainSampleHandler handler_;
  void* context_;
  fdds::TypeSupport type_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  coopnav::Envelope envelope_in_, envelope_out_;
};

}  // namespace

std::unique_ptr<PlainEndpoint> make_plain_endpoint(bus::Vendor vendor, int domain, const std::string& xml,
                                                   const bus::TopicSpec& spec, PlainSampleHandler handler,
                                                   void* context) {
  if (vendor == bus::Vendor::cyclone)
    return std::make_unique<CyclonePlain>(domain, xml, spec, handler, context);
  return std::make_unique<FastPlain>(domain, xml, spec, handler, context);
}

}  // namespace coopnav::bench
