// Fast DDS 2.9 backend: coopnav::Envelope (fastddsgen) over the DDS C++ API.
#include <cstring>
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
#include <map>
#include <mutex>
#include <string>

#include "backend.hpp"
#include "coopnav.h"
#include "coopnav/bus/bus.hpp"
#include "coopnavPubSubTypes.h"

namespace coopnav::bus::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;

constexpr const char* kProfile = "coopnav_participant";
constexpr std::int32_t kMaxInstances = 4096;

HandleId to_id(const InstanceHandle_t& h) {
  HandleId id{};
  const eprosima::fastrtps::rtps::octet* bytes = h.value;
  std::memcpy(id.data(), bytes, id.size());
  return id;
}

eprosima::fastrtps::Duration_t to_duration(std::int64_t ns) {
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

template <class Qos>
void apply_common(Qos& q, const TopicSpec& spec) {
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
  q.liveliness().lease_duration = to_duration(kLivelinessLeaseNs);
  if (spec.deadline_ns > 0) q.deadline().period = to_duration(spec.deadline_ns);
  // Payloads are unbounded: let the history grow its buffers as needed.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

class FastParticipant;

class FastWriter final : public EnvelopeWriter {
 public:
  FastWriter(std::shared_ptr<FastParticipant> owner, fdds::DataWriter* writer);
  ~FastWriter() override;

  bool write(const std::string& vehicle, const std::string& subject, std::uint64_t seq, std::int64_t stamp_ns,
             const std::uint8_t* payload, std::size_t size) override {
    std::lock_guard lock(mutex_);  // the envelope is reused
    envelope_.vehicle(vehicle);
    envelope_.subject(subject);
    envelope_.seq(seq);
    envelope_.stamp_ns(stamp_ns);
    envelope_.payload().assign(payload, payload + size);
    return writer_->write(&envelope_);
  }
  void assert_liveliness() override { (void)writer_->assert_liveliness(); }
  void wait_for_acks(std::int64_t timeout_ns) override {
    (void)writer_->wait_for_acknowledgments(to_duration(timeout_ns));
  }
  std::size_t matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    if (writer_->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return static_cast<std::size_t>(st.current_count);
  }

 private:
  std::shared_ptr<FastParticipant> owner_;
  fdds::DataWriter* writer_;
  std::mutex mutex_;
  coopnav::Envelope envelope_;
};

class FastReader final : public EnvelopeReader, private fdds::DataReaderListener {
 public:
  FastReader(std::shared_ptr<FastParticipant> owner, ReaderListener& listener)
      : owner_(std::move(owner)), listener_(listener) {}
  ~FastReader() override;
  void attach(fdds::Subscriber* subscriber, fdds::Topic* topic, const TopicSpec& spec) {
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    apply_common(q, spec);
    reader_ = subscriber->create_datareader(topic, q, this, fdds::StatusMask::all());
    if (reader_ == nullptr)
      throw BusError("Fast DDS create_datareader(" + std::string(spec.name) + ") failed");
  }
  std::size_t matched_writers() const override {
    fdds::SubscriptionMatchedStatus st;
    if (reader_->get_subscription_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
    return static_cast<std::size_t>(st.current_count);
  }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&envelope_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      RawSample s;
      s.vehicle = envelope_.vehicle();
      s.subject = envelope_.subject();
      s.seq = envelope_.seq();
      s.stamp_ns = envelope_.stamp_ns();
      s.payload = envelope_.payload().data();
      s.size = envelope_.payload().size();
      s.writer = to_id(info.publication_handle);
      s.instance = to_id(info.instance_handle);
      listener_.on_sample(s);
    }
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& st) override {
    if (st.not_alive_count_change > 0) {
      listener_.on_writer_lost(to_id(st.last_publication_handle), LeftReason::liveliness_lost);
    } else if (st.alive_count_change < 0) {
      listener_.on_writer_lost(to_id(st.last_publication_handle), LeftReason::writer_gone);
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& st) override {
    if (st.current_count_change < 0)
      listener_.on_writer_lost(to_id(st.last_publication_handle), LeftReason::writer_gone);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& st) override {
    listener_.on_deadline_missed(to_id(st.last_instance_handle));
  }

  std::shared_ptr<FastParticipant> owner_;
  ReaderListener& listener_;
  fdds::DataReader* reader_ = nullptr;
  coopnav::Envelope envelope_;  // reused by the listener thread
};

class FastParticipant final : public Participant, public std::enable_shared_from_this<FastParticipant> {
 public:
  FastParticipant(int domain, const std::string& xml) : type_(new coopnav::EnvelopePubSubType()) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    {
      // Profiles must be loaded before any default QoS is read. Fast DDS keeps
      // them per process and refuses a second profile of the same name, so one
      // configuration text is loaded once and a different one is an error.
      std::lock_guard lock(factory_mutex());
      std::string& loaded = loaded_xml();
      if (loaded.empty()) {
        // A profile loaded outside the bus (probe_participant, a plain vendor
        // program in the same process) is used as it is: loading it again makes
        // Fast DDS log an error about a second transport of the same id.
        fdds::DomainParticipantQos existing;
        if (factory->get_participant_qos_from_profile(kProfile, existing) != ReturnCode_t::RETCODE_OK) {
          xml_rejected_ =
              factory->load_XML_profiles_string(xml.c_str(), xml.size()) != ReturnCode_t::RETCODE_OK;
          if (!xml_rejected_) loaded = xml;
        }
      } else if (loaded != xml) {
        throw BusError("a different Fast DDS configuration is already loaded in this process");
      }
    }
    participant_ = factory->create_participant_with_profile(static_cast<fdds::DomainId_t>(domain), kProfile);
    if (participant_ == nullptr) {
      throw BusError(xml_rejected_
                         ? "Fast DDS rejected the XML configuration (a participant profile named '" +
                               std::string(kProfile) + "' is expected)"
                         : std::string("Fast DDS create_participant_with_profile failed"));
    }
    if (type_.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      cleanup();
      throw BusError("Fast DDS register_type(coopnav::Envelope) failed");
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      cleanup();
      throw BusError("Fast DDS create_publisher/create_subscriber failed");
    }
  }
  ~FastParticipant() override { cleanup(); }

  std::unique_ptr<EnvelopeWriter> create_writer(const TopicSpec& spec) override {
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    apply_common(q, spec);
    q.writer_data_lifecycle().autodispose_unregistered_instances = true;
    fdds::DataWriter* w = publisher_->create_datawriter(topic(spec), q, nullptr);
    if (w == nullptr) throw BusError("Fast DDS create_datawriter(" + std::string(spec.name) + ") failed");
    return std::make_unique<FastWriter>(shared_from_this(), w);
  }

  std::unique_ptr<EnvelopeReader> create_reader(const TopicSpec& spec, ReaderListener& listener) override {
    auto r = std::make_unique<FastReader>(shared_from_this(), listener);
    r->attach(subscriber_, topic(spec), spec);
    return r;
  }

  void delete_writer(fdds::DataWriter* w) { publisher_->delete_datawriter(w); }
  void delete_reader(fdds::DataReader* r) { subscriber_->delete_datareader(r); }

 private:
  static std::mutex& factory_mutex() {
    static std::mutex m;
    return m;
  }
  static std::string& loaded_xml() {
    static std::string xml;
    return xml;
  }

  fdds::Topic* topic(const TopicSpec& spec) {
    std::lock_guard lock(mutex_);
    const std::string name(spec.name);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::Topic* t = participant_->create_topic(name, type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw BusError("Fast DDS create_topic(" + name + ") failed");
    topics_.emplace(name, t);
    return t;
  }

  void cleanup() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  fdds::TypeSupport type_;
  bool xml_rejected_ = false;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, fdds::Topic*> topics_;
};

FastWriter::FastWriter(std::shared_ptr<FastParticipant> owner, fdds::DataWriter* writer)
    : owner_(std::move(owner)), writer_(writer) {}
FastWriter::~FastWriter() { owner_->delete_writer(writer_); }

FastReader::~FastReader() {
  if (reader_ == nullptr) return;
  reader_->set_listener(nullptr);
  owner_->delete_reader(reader_);
}

}  // namespace

std::shared_ptr<Participant> make_fastdds_participant(int domain, const std::string& config_xml) {
  return std::make_shared<FastParticipant>(domain, config_xml);
}

}  // namespace coopnav::bus::detail
