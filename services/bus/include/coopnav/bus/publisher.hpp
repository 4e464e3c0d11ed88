// Publisher<Msg>: writes one Protobuf message type on its topic of the table.
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "coopnav/bus/bus.hpp"
#include "coopnav/bus/local_write.hpp"
#include "coopnav/bus/topics.hpp"
#include "coopnav/v1/common.pb.h"

namespace coopnav::bus {

enum class PublishResult {
  ok,
  missing_stamp,  // header.t_gps_ns was not set (stamps are taken at measurement time)
  oversized,      // serialized message larger than the topic's max_payload_bytes
  dds_error,      // the vendor refused the write
};
std::string_view to_string(PublishResult r);

namespace detail {
class PublisherCore {
 public:
  // Throws std::invalid_argument when `topic` is unknown or carries another message type.
  PublisherCore(const Bus& bus, std::string_view topic, std::string_view message_type);
  ~PublisherCore();
  PublisherCore(const PublisherCore&) = delete;
  PublisherCore& operator=(const PublisherCore&) = delete;

  const TopicSpec& spec() const;
  const std::string& vehicle() const;
  const BusState* bus() const;
  PublishResult write(std::string_view subject, std::uint64_t seq, std::int64_t stamp_ns,
                      const std::uint8_t* payload, std::size_t size);
  PublishResult refuse(PublishResult reason);
  std::size_t matched_readers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
}  // namespace detail

template <class Msg>
class Publisher {
 public:
  Publisher(const Bus& bus, std::string_view topic) : core_(bus, topic, Msg::descriptor()->full_name()) {}

  // Fills msg.header (schema, vehicle, seq, message_type; t_gps_ns must already be
  // set by the caller), serializes and writes it. `subject` is the second key.
  PublishResult publish(Msg& msg, std::string_view subject = {}) {
    v1::Header* header = msg.mutable_header();
    if (header->t_gps_ns() == 0) return core_.refuse(PublishResult::missing_stamp);
    header->set_schema(v1::SCHEMA_VERSION_1);
    if (header->vehicle() != core_.vehicle()) header->set_vehicle(core_.vehicle());
    if (header->message_type() != Msg::descriptor()->full_name())
      header->set_message_type(Msg::descriptor()->full_name());
    header->set_seq(++seq_);
    const std::size_t size = msg.ByteSizeLong();
    if (size > core_.spec().max_payload_bytes) return core_.refuse(PublishResult::oversized);
    if (buffer_.size() < size) buffer_.resize(size);
    msg.SerializeWithCachedSizesToArray(buffer_.data());
    const detail::LocalWrite local{core_.bus(), &core_.spec(), &msg, buffer_.data(), size};
    const detail::LocalWriteScope scope(local);
    return core_.write(subject, seq_, header->t_gps_ns(), buffer_.data(), size);
  }

  std::uint64_t last_seq() const { return seq_; }
  std::size_t matched_readers() const { return core_.matched_readers(); }
  const TopicSpec& spec() const { return core_.spec(); }

 private:
  detail::PublisherCore core_;
  std::uint64_t seq_ = 0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace coopnav::bus
