// Cyclone DDS 0.10 backend: coopnav_Envelope (idlc -l c) over the C API.
#include <dds/dds.h>

#include <cstring>
#include <map>
#include <mutex>
#include <string>

#include "backend.hpp"
#include "coopnav.h"
#include "coopnav/bus/bus.hpp"

namespace coopnav::bus::detail {
namespace {

HandleId to_id(dds_instance_handle_t h) {
  HandleId id{};
  std::memcpy(id.data(), &h, sizeof h);
  return id;
}

std::string cyclone_error(const std::string& what, dds_return_t rc) {
  return what + ": " + dds_strretcode(rc);
}

// A Cyclone domain can be configured once per process; two buses on one domain
// id (tests, benchmarks) share it, and it is deleted with its last user.
class DomainRegistry {
 public:
  void acquire(int domain, const std::string& xml) {
    std::lock_guard lock(mutex_);
    Entry& e = domains_[domain];
    if (e.users++ > 0) return;
    e.handle = dds_create_domain(static_cast<dds_domainid_t>(domain), xml.c_str());
    if (e.handle < 0) {
      const dds_return_t rc = e.handle;
      domains_.erase(domain);
      throw BusError(cyclone_error("Cyclone DDS rejected the configuration (dds_create_domain)", rc));
    }
  }
  void release(int domain) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain);
    if (it == domains_.end() || --it->second.users > 0) return;
    dds_delete(it->second.handle);
    domains_.erase(it);
  }

 private:
  struct Entry {
    dds_entity_t handle = 0;
    int users = 0;
  };
  std::mutex mutex_;
  std::map<int, Entry> domains_;
};

DomainRegistry& domains() {
  static DomainRegistry registry;
  return registry;
}

dds_qos_t* endpoint_qos(const TopicSpec& spec) {
  dds_qos_t* q = dds_create_qos();
  const bool reliable = spec.qos != QosClass::sensor_stream;
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(
      q, spec.qos == QosClass::latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, spec.history_depth);
  dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, kLivelinessLeaseNs);
  if (spec.deadline_ns > 0) dds_qset_deadline(q, spec.deadline_ns);
  // XCDR1: a Cyclone XCDR2 writer matches a Fast DDS 2.9 reader but delivers nothing.
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

class CycloneParticipant;

class CycloneWriter final : public EnvelopeWriter {
 public:
  CycloneWriter(std::shared_ptr<Participant> owner, dds_entity_t writer)
      : owner_(std::move(owner)), writer_(writer) {}
  ~CycloneWriter() override { dds_delete(writer_); }

  bool write(const std::string& vehicle, const std::string& subject, std::uint64_t seq, std::int64_t stamp_ns,
             const std::uint8_t* payload, std::size_t size) override {
    coopnav_Envelope e{};
    e.vehicle = const_cast<char*>(vehicle.c_str());
    e.subject = const_cast<char*>(subject.c_str());
    e.seq = seq;
    e.stamp_ns = stamp_ns;
    e.payload._buffer = const_cast<std::uint8_t*>(payload);
    e.payload._length = static_cast<std::uint32_t>(size);
    e.payload._maximum = static_cast<std::uint32_t>(size);
    e.payload._release = false;
    return dds_write(writer_, &e) == DDS_RETCODE_OK;
  }
  void assert_liveliness() override { (void)dds_assert_liveliness(writer_); }
  void wait_for_acks(std::int64_t timeout_ns) override { (void)dds_wait_for_acks(writer_, timeout_ns); }
  std::size_t matched_readers() const override {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_, &st) != DDS_RETCODE_OK) return 0;
    return st.current_count;
  }

 private:
  std::shared_ptr<Participant> owner_;
  dds_entity_t writer_;
};

class CycloneReader final : public EnvelopeReader {
 public:
  CycloneReader(std::shared_ptr<Participant> owner, ReaderListener& listener)
      : owner_(std::move(owner)), listener_(listener) {}
  ~CycloneReader() override {
    // dds_delete waits for listener callbacks in progress.
    if (reader_ > 0) dds_delete(reader_);
  }

  void attach(dds_entity_t participant, dds_entity_t topic, const TopicSpec& spec) {
    dds_qos_t* q = endpoint_qos(spec);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycloneReader::on_data);
    dds_lset_liveliness_changed(l, &CycloneReader::on_liveliness);
    dds_lset_subscription_matched(l, &CycloneReader::on_matched);
    dds_lset_requested_deadline_missed(l, &CycloneReader::on_deadline);
    reader_ = dds_create_reader(participant, topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (reader_ < 0)
      throw BusError(cyclone_error("dds_create_reader(" + std::string(spec.name) + ")", reader_));
  }

  std::size_t matched_writers() const override {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_, &st) != DDS_RETCODE_OK) return 0;
    return st.current_count;
  }

 private:
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    constexpr int kBatch = 16;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);  // loaned
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;  // state-only: peers come from listener statuses
        const auto* e = static_cast<const coopnav_Envelope*>(samples[i]);
        RawSample s;
        s.vehicle = e->vehicle ? e->vehicle : "";
        s.subject = e->subject ? e->subject : "";
        s.seq = e->seq;
        s.stamp_ns = e->stamp_ns;
        s.payload = e->payload._buffer;
        s.size = e->payload._length;
        s.writer = to_id(infos[i].publication_handle);
        s.instance = to_id(infos[i].instance_handle);
        self->listener_.on_sample(s);
      }
      dds_return_loan(reader, samples, n);
      if (n < kBatch) return;
    }
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t st, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    if (st.not_alive_count_change > 0) {
      self->listener_.on_writer_lost(to_id(st.last_publication_handle), LeftReason::liveliness_lost);
    } else if (st.alive_count_change < 0) {
      self->listener_.on_writer_lost(to_id(st.last_publication_handle), LeftReason::writer_gone);
    }
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t st, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    if (st.current_count_change < 0) {
      self->listener_.on_writer_lost(to_id(st.last_publication_handle), LeftReason::writer_gone);
    }
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t st, void* arg) {
    static_cast<CycloneReader*>(arg)->listener_.on_deadline_missed(to_id(st.last_instance_handle));
  }

  std::shared_ptr<Participant> owner_;
  ReaderListener& listener_;
  dds_entity_t reader_ = 0;
};

class CycloneParticipant final : public Participant, public std::enable_shared_from_this<CycloneParticipant> {
 public:
  CycloneParticipant(int domain, const std::string& xml) : domain_(domain) {
    domains().acquire(domain, xml);
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    if (participant_ < 0) {
      const dds_return_t rc = participant_;
      domains().release(domain);
      throw BusError(cyclone_error("dds_create_participant", rc));
    }
  }
  ~CycloneParticipant() override {
    dds_delete(participant_);
    domains().release(domain_);
  }

  std::unique_ptr<EnvelopeWriter> create_writer(const TopicSpec& spec) override {
    dds_qos_t* q = endpoint_qos(spec);
    dds_qset_writer_data_lifecycle(q, true);
    const dds_entity_t w = dds_create_writer(participant_, topic(spec), q, nullptr);
    dds_delete_qos(q);
    if (w < 0) throw BusError(cyclone_error("dds_create_writer(" + std::string(spec.name) + ")", w));
    return std::make_unique<CycloneWriter>(shared_from_this(), w);
  }

  std::unique_ptr<EnvelopeReader> create_reader(const TopicSpec& spec, ReaderListener& listener) override {
    auto r = std::make_unique<CycloneReader>(shared_from_this(), listener);
    r->attach(participant_, topic(spec), spec);
    return r;
  }

 private:
  dds_entity_t topic(const TopicSpec& spec) {
    std::lock_guard lock(mutex_);
    const std::string name(spec.name);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    const dds_entity_t t =
        dds_create_topic(participant_, &coopnav_Envelope_desc, name.c_str(), nullptr, nullptr);
    if (t < 0) throw BusError(cyclone_error("dds_create_topic(" + name + ")", t));
    topics_.emplace(name, t);
    return t;
  }

  int domain_;
  dds_entity_t participant_ = 0;
  std::mutex mutex_;
  std::map<std::string, dds_entity_t> topics_;
};

}  // namespace

std::shared_ptr<Participant> make_cyclone_participant(int domain, const std::string& config_xml) {
  return std::make_shared<CycloneParticipant>(domain, config_xml);
}

}  // namespace coopnav::bus::detail
