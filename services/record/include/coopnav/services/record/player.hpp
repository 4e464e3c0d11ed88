// Replaying a recording: load_recording() reads an MCAP file written by the Recorder (every
// complete chunk of a cut one too) into messages in log-time order; Player publishes them on
// the bus again, each from a bus of its recorded vehicle (the bus stamps the sender), with its
// recorded subject and its source stamp. Channels that are not coopnav topics, and payloads
// that do not decode, are counted and skipped, never published.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/publisher.hpp"
#include "coopnav/services/record/mcap_reader.hpp"

namespace coopnav::record {

struct RecordedMessage {
  std::size_t topic = 0;  // index in bus::topic_table()
  std::string vehicle, subject;
  std::uint32_t sequence = 0;
  std::int64_t log_ns = 0, publish_ns = 0;
  std::string data;
};

struct Recording {
  std::vector<RecordedMessage> messages;         // by log time (file order among equal times)
  std::map<std::string, std::uint64_t> skipped;  // reason ("replay.unknown_topic", ...) -> count
  bool truncated = false;                        // a cut file: its complete chunks were read
  std::string truncation;
};

// Throws McapError for an unreadable or corrupt file, std::invalid_argument for an unknown
// topic in `topics` (empty: every topic).
Recording load_recording(const std::string& path, const std::vector<std::string>& topics = {});

class Player {
 public:
  // Makes the bus of a recorded vehicle, on first use.
  using BusFactory = std::function<std::unique_ptr<bus::Bus>(const std::string& vehicle)>;
  explicit Player(BusFactory make_bus);
  ~Player();
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;

  // Decodes and publishes one message; a payload that does not decode is counted
  // ("replay.decode_failed") and returns false, as does a write the bus refuses.
  bool publish(const RecordedMessage& m);
  // Makes the bus and the publisher `m` needs without publishing (so that DDS discovery can
  // run before the first message).
  void prepare(const RecordedMessage& m);

  std::uint64_t published() const { return published_; }
  const std::map<std::string, std::uint64_t>& refused() const { return refused_; }
  // The buses made so far (one per vehicle).
  std::vector<const bus::Bus*> buses() const;

  struct AnyPublisher;  // one topic's typed publisher (player.cpp)

 private:
  struct Sender;
  AnyPublisher& publisher(const RecordedMessage& m);
  BusFactory make_bus_;
  std::map<std::string, std::unique_ptr<Sender>> senders_;
  std::uint64_t published_ = 0;
  std::map<std::string, std::uint64_t> refused_;
};

}  // namespace coopnav::record
