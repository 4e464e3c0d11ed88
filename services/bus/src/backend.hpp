// The vendor-neutral interface the two DDS backends implement. Private to the bus.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "coopnav/bus/peer_event.hpp"
#include "coopnav/bus/topics.hpp"

namespace coopnav::bus::detail {

// A DDS instance or publication handle, vendor-neutral: Cyclone's 64-bit handles
// and Fast DDS's 16-byte GUID-based handles both fit.
using HandleId = std::array<std::uint8_t, 16>;

struct RawSample {
  std::string_view vehicle;
  std::string_view subject;
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  const std::uint8_t* payload = nullptr;
  std::size_t size = 0;
  HandleId writer{};    // publication handle
  HandleId instance{};  // instance handle (vehicle, subject)
};

// A sample with seq 0 and an empty payload is a writer's goodbye: it is written
// just before a clean deletion, because a Fast DDS 2.9 reader is not told at once
// when a Cyclone writer is deleted (it notices the lease expiry a second later).
inline constexpr std::uint64_t kGoodbyeSeq = 0;

// Called on the vendor's listener thread, one call at a time per reader.
class ReaderListener {
 public:
  virtual void on_sample(const RawSample& sample) = 0;
  virtual void on_writer_lost(const HandleId& writer, LeftReason reason) = 0;
  virtual void on_deadline_missed(const HandleId& instance) = 0;

 protected:
  ~ReaderListener() = default;
};

class EnvelopeWriter {
 public:
  virtual ~EnvelopeWriter() = default;
  // vehicle and subject are NUL-terminated. Returns false when the vendor refuses.
  virtual bool write(const std::string& vehicle, const std::string& subject, std::uint64_t seq,
                     std::int64_t stamp_ns, const std::uint8_t* payload, std::size_t size) = 0;
  virtual void assert_liveliness() = 0;
  virtual std::size_t matched_readers() const = 0;
  // Waits until reliable readers acknowledged everything written, at most `timeout_ns`.
  virtual void wait_for_acks(std::int64_t timeout_ns) = 0;
};

class EnvelopeReader {
 public:
  virtual ~EnvelopeReader() = default;  // detaches the listener and deletes the reader
  virtual std::size_t matched_writers() const = 0;
};

class Participant {
 public:
  virtual ~Participant() = default;
  virtual std::unique_ptr<EnvelopeWriter> create_writer(const TopicSpec& spec) = 0;
  virtual std::unique_ptr<EnvelopeReader> create_reader(const TopicSpec& spec, ReaderListener& listener) = 0;
};

// Both throw BusError with the vendor's reason.
std::shared_ptr<Participant> make_cyclone_participant(int domain, const std::string& config_xml);
std::shared_ptr<Participant> make_fastdds_participant(int domain, const std::string& config_xml);
// Never throws; `now_gps_ns` is the owning bus's clock (deadlines are judged on it).
std::shared_ptr<Participant> make_inproc_participant(int domain, std::function<std::int64_t()> now_gps_ns);

}  // namespace coopnav::bus::detail
