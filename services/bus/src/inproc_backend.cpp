// The in-process backend: every Bus of one process on the same domain id shares one
// Domain object, and a write hands the sample to each matched reader synchronously,
// on the writer's thread. No thread of its own and no network: with a StepClock a
// whole swarm runs in one process deterministically (the order of deliveries is the
// order of writes). QoS as the services rely on it from DDS:
//   - reliable: nothing is lost between a write and a matched reader (best effort too);
//   - latched: each writer keeps its last history_depth samples per instance and hands
//     them to readers created later (transient-local), until the writer is deleted;
//   - deadline: an instance silent for longer than the topic's deadline, on the reader's
//     clock, is reported once (checked on writes and by inproc::check_deadlines);
//   - liveliness: a deleted writer is writer_gone (its goodbye), a killed participant
//     (inproc::kill) liveliness_lost, with nothing more delivered from it.
#include <algorithm>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "backend.hpp"
#include "bus_state.hpp"
#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/inproc.hpp"

namespace coopnav::bus::detail {
namespace {

HandleId to_id(std::uint64_t n) {
  HandleId id{};
  std::memcpy(id.data(), &n, sizeof n);
  return id;
}

struct StoredSample {
  std::string vehicle, subject;
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::vector<std::uint8_t> payload;
};

struct ReaderEntry;

struct WriterEntry {
  std::uint64_t id = 0;
  std::uint64_t participant = 0;
  const TopicSpec* spec = nullptr;
  bool dead = false;  // killed: nothing more is delivered, no goodbye
  // latched topics: the last history_depth samples per instance, for late joiners
  std::map<std::pair<std::string, std::string>, std::deque<StoredSample>> history;
};

struct ReaderEntry {
  std::uint64_t participant = 0;
  const TopicSpec* spec = nullptr;
  ReaderListener* listener = nullptr;
  std::function<std::int64_t()> now;
  // One call at a time per reader; recursive because a handler may publish on a topic
  // that this same reader receives (its delivery then nests on the same thread).
  std::recursive_mutex call_mutex;
  bool alive = true;
  struct InstanceSeen {
    std::int64_t last_arrival_ns = 0;
    bool missed = false;
  };
  std::map<std::uint64_t, InstanceSeen> instances;  // guarded by call_mutex
  std::set<std::uint64_t> writers_heard;            // guarded by call_mutex
};

class InprocDomain {
 public:
  explicit InprocDomain(int id) : id_(id) {}

  std::uint64_t new_participant() {
    std::lock_guard lock(mutex_);
    return ++next_id_;
  }

  std::shared_ptr<WriterEntry> add_writer(std::uint64_t participant, const TopicSpec& spec) {
    auto w = std::make_shared<WriterEntry>();
    std::lock_guard lock(mutex_);
    w->id = ++next_id_;
    w->participant = participant;
    w->spec = &spec;
    writers_.push_back(w);
    return w;
  }

  void remove_writer(const std::shared_ptr<WriterEntry>& w) {
    {
      std::lock_guard lock(mutex_);
      writers_.erase(std::remove(writers_.begin(), writers_.end(), w), writers_.end());
    }
    // A killed writer was reported then; a deleted one is reported by its goodbye sample.
  }

  std::shared_ptr<ReaderEntry> add_reader(std::uint64_t participant, const TopicSpec& spec,
                                          ReaderListener& listener, std::function<std::int64_t()> now) {
    auto r = std::make_shared<ReaderEntry>();
    r->participant = participant;
    r->spec = &spec;
    r->listener = &listener;
    r->now = std::move(now);
    std::vector<StoredSample> late;
    std::vector<std::uint64_t> late_writers;
    {
      std::lock_guard lock(mutex_);
      readers_.push_back(r);
      if (spec.qos == QosClass::latched) {
        for (const auto& w : writers_) {
          if (w->spec != &spec || w->dead) continue;
          for (const auto& [key, samples] : w->history) {
            for (const StoredSample& s : samples) {
              late.push_back(s);
              late_writers.push_back(w->id);
            }
          }
        }
      }
    }
    for (std::size_t i = 0; i < late.size(); ++i) deliver(*r, late_writers[i], late[i]);
    return r;
  }

  void remove_reader(const std::shared_ptr<ReaderEntry>& r) {
    {
      std::lock_guard lock(mutex_);
      readers_.erase(std::remove(readers_.begin(), readers_.end(), r), readers_.end());
    }
    std::lock_guard call(r->call_mutex);  // waits for a delivery in progress
    r->alive = false;
  }

  bool write(WriterEntry& w, const std::string& vehicle, const std::string& subject, std::uint64_t seq,
             std::int64_t stamp_ns, const std::uint8_t* payload, std::size_t size) {
    StoredSample s{vehicle, subject, seq, stamp_ns, std::vector<std::uint8_t>(payload, payload + size)};
    std::vector<std::shared_ptr<ReaderEntry>> targets;
    {
      std::lock_guard lock(mutex_);
      if (w.dead) return true;  // a killed process's writes go nowhere
      if (w.spec->qos == QosClass::latched && !(seq == kGoodbyeSeq && size == 0)) {
        auto& h = w.history[{vehicle, subject}];
        h.push_back(s);
        while (h.size() > static_cast<std::size_t>(std::max(1, w.spec->history_depth))) h.pop_front();
      }
      for (const auto& r : readers_)
        if (r->spec == w.spec) targets.push_back(r);
    }
    for (const auto& r : targets) deliver(*r, w.id, s);
    check_deadlines();
    return true;
  }

  std::size_t matched_readers(const WriterEntry& w) const {
    std::lock_guard lock(mutex_);
    if (w.dead) return 0;
    return static_cast<std::size_t>(
        std::count_if(readers_.begin(), readers_.end(), [&](const auto& r) { return r->spec == w.spec; }));
  }

  std::size_t matched_writers(const ReaderEntry& r) const {
    std::lock_guard lock(mutex_);
    return static_cast<std::size_t>(std::count_if(
        writers_.begin(), writers_.end(), [&](const auto& w) { return w->spec == r.spec && !w->dead; }));
  }

  // Marks every writer of the participant dead and tells the readers that heard them.
  void kill(std::uint64_t participant) {
    std::vector<std::uint64_t> killed;
    std::vector<std::shared_ptr<ReaderEntry>> targets;
    {
      std::lock_guard lock(mutex_);
      for (const auto& w : writers_) {
        if (w->participant != participant || w->dead) continue;
        w->dead = true;
        w->history.clear();
        killed.push_back(w->id);
      }
      targets = readers_;
    }
    for (const auto& r : targets) {
      std::lock_guard call(r->call_mutex);
      if (!r->alive) continue;
      for (std::uint64_t id : killed) {
        if (r->writers_heard.erase(id) > 0)
          r->listener->on_writer_lost(to_id(id), LeftReason::liveliness_lost);
      }
    }
  }

  void check_deadlines() {
    std::vector<std::shared_ptr<ReaderEntry>> targets;
    {
      std::lock_guard lock(mutex_);
      for (const auto& r : readers_)
        if (r->spec->deadline_ns > 0) targets.push_back(r);
    }
    for (const auto& r : targets) {
      std::lock_guard call(r->call_mutex);
      if (!r->alive) continue;
      const std::int64_t now = r->now();
      for (auto& [instance, seen] : r->instances) {
        if (seen.missed || now - seen.last_arrival_ns <= r->spec->deadline_ns) continue;
        seen.missed = true;
        r->listener->on_deadline_missed(to_id(instance));
      }
    }
  }

  int id() const { return id_; }

 private:
  std::uint64_t instance_id(const std::string& vehicle, const std::string& subject) {
    std::lock_guard lock(mutex_);
    auto [it, added] = instances_.try_emplace({vehicle, subject}, next_id_ + 1);
    if (added) ++next_id_;
    return it->second;
  }

  void deliver(ReaderEntry& r, std::uint64_t writer, const StoredSample& s) {
    const std::uint64_t instance = instance_id(s.vehicle, s.subject);
    std::lock_guard call(r.call_mutex);
    if (!r.alive) return;
    const bool goodbye = s.seq == kGoodbyeSeq && s.payload.empty();
    if (!goodbye) {
      r.writers_heard.insert(writer);
      r.instances[instance] = ReaderEntry::InstanceSeen{r.now(), false};
    } else {
      r.writers_heard.erase(writer);
    }
    RawSample raw;
    raw.vehicle = s.vehicle;
    raw.subject = s.subject;
    raw.seq = s.seq;
    raw.stamp_ns = s.stamp_ns;
    raw.payload = s.payload.data();
    raw.size = s.payload.size();
    raw.writer = to_id(writer);
    raw.instance = to_id(instance);
    r.listener->on_sample(raw);
  }

  int id_;
  mutable std::mutex mutex_;
  std::uint64_t next_id_ = 0;
  std::vector<std::shared_ptr<WriterEntry>> writers_;
  std::vector<std::shared_ptr<ReaderEntry>> readers_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> instances_;
};

// Domains live while a participant uses them.
class InprocRegistry {
 public:
  std::shared_ptr<InprocDomain> acquire(int domain) {
    std::lock_guard lock(mutex_);
    auto& weak = domains_[domain];
    auto d = weak.lock();
    if (!d) {
      d = std::make_shared<InprocDomain>(domain);
      weak = d;
    }
    return d;
  }
  std::shared_ptr<InprocDomain> find(int domain) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain);
    return it == domains_.end() ? nullptr : it->second.lock();
  }

 private:
  std::mutex mutex_;
  std::map<int, std::weak_ptr<InprocDomain>> domains_;
};

InprocRegistry& registry() {
  static InprocRegistry r;
  return r;
}

class InprocWriter final : public EnvelopeWriter {
 public:
  InprocWriter(std::shared_ptr<InprocDomain> domain, std::shared_ptr<WriterEntry> entry)
      : domain_(std::move(domain)), entry_(std::move(entry)) {}
  ~InprocWriter() override { domain_->remove_writer(entry_); }
  bool write(const std::string& vehicle, const std::string& subject, std::uint64_t seq, std::int64_t stamp_ns,
             const std::uint8_t* payload, std::size_t size) override {
    return domain_->write(*entry_, vehicle, subject, seq, stamp_ns, payload, size);
  }
  void assert_liveliness() override {}
  std::size_t matched_readers() const override { return domain_->matched_readers(*entry_); }
  void wait_for_acks(std::int64_t) override {}  // delivery is synchronous

 private:
  std::shared_ptr<InprocDomain> domain_;
  std::shared_ptr<WriterEntry> entry_;
};

class InprocReader final : public EnvelopeReader {
 public:
  InprocReader(std::shared_ptr<InprocDomain> domain, std::shared_ptr<ReaderEntry> entry)
      : domain_(std::move(domain)), entry_(std::move(entry)) {}
  ~InprocReader() override { domain_->remove_reader(entry_); }
  std::size_t matched_writers() const override { return domain_->matched_writers(*entry_); }

 private:
  std::shared_ptr<InprocDomain> domain_;
  std::shared_ptr<ReaderEntry> entry_;
};

class InprocParticipant final : public Participant {
 public:
  InprocParticipant(std::shared_ptr<InprocDomain> domain, std::function<std::int64_t()> now)
      : domain_(std::move(domain)), now_(std::move(now)), id_(domain_->new_participant()) {}
  std::unique_ptr<EnvelopeWriter> create_writer(const TopicSpec& spec) override {
    return std::make_unique<InprocWriter>(domain_, domain_->add_writer(id_, spec));
  }
  std::unique_ptr<EnvelopeReader> create_reader(const TopicSpec& spec, ReaderListener& listener) override {
    return std::make_unique<InprocReader>(domain_, domain_->add_reader(id_, spec, listener, now_));
  }
  void kill() { domain_->kill(id_); }

 private:
  std::shared_ptr<InprocDomain> domain_;
  std::function<std::int64_t()> now_;
  std::uint64_t id_;
};

}  // namespace

std::shared_ptr<Participant> make_inproc_participant(int domain, std::function<std::int64_t()> now_gps_ns) {
  return std::make_shared<InprocParticipant>(registry().acquire(domain), std::move(now_gps_ns));
}

}  // namespace coopnav::bus::detail

namespace coopnav::bus::inproc {

void kill(const Bus& bus) {
  auto* p = dynamic_cast<detail::InprocParticipant*>(bus.state()->participant.get());
  if (p == nullptr) throw BusError("inproc::kill: the bus is not on the in-process backend");
  p->kill();
}

void check_deadlines(int domain) {
  if (auto d = detail::registry().find(domain)) d->check_deadlines();
}

}  // namespace coopnav::bus::inproc
