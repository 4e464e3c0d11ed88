// Where receiver bytes come from: a serial device, a TCP server, or a file.
// POSIX only; reads wait with a timeout so a caller can stop cleanly.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "coopnav/gnss/receiver.hpp"

namespace coopnav::gnss {

class ByteStream {
 public:
  // Raw 8N1 serial port at baud (9600 ... 921600). Throws std::runtime_error naming the device.
  static ByteStream open_serial(const std::string& device, int baud);
  // TCP client, e.g. a receiver's or NTRIP caster's raw port. Throws std::runtime_error.
  static ByteStream connect_tcp(const std::string& host, std::uint16_t port);
  // A recorded log. Throws std::runtime_error naming the file.
  static ByteStream open_file(const std::string& path);

  ByteStream(ByteStream&& other) noexcept;
  ByteStream& operator=(ByteStream&& other) noexcept;
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;
  ~ByteStream();

  // Bytes read into buffer: > 0 data, 0 nothing within timeout_ms, -1 end of stream or error.
  long read_some(std::span<std::uint8_t> buffer, int timeout_ms);
  const std::string& name() const { return name_; }

 private:
  ByteStream(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  int fd_ = -1;
  std::string name_;
};

// Feeds a stream into a decoder until the stream ends or stop() returns true
// (checked at least every 100 ms). Returns the number of bytes fed.
std::uint64_t pump(ByteStream& stream, ReceiverDecoder& decoder, const std::function<bool()>& stop = {});

}  // namespace coopnav::gnss
