// MCAP records and their in-memory form, shared by the writer and the reader
// (the MCAP specification, major version 0: magic, Header, data section with Chunks and
// MessageIndex records, DataEnd, summary section, summary offsets, Footer, magic).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

namespace coopnav::record {

// Anything wrong with a file: it cannot be opened, read or written (the reason from the
// system, e.g. "No space left on device"), or its content is not a valid MCAP file (what
// and at which byte offset).
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

enum class Compression { none, zstd };
// "" or "zstd", the names the Chunk record carries.
std::string_view to_string(Compression c);

struct Schema {
  std::uint16_t id = 0;  // never 0
  std::string name;      // e.g. coopnav.v1.NavState
  std::string encoding;  // e.g. protobuf
  std::string data;      // e.g. a serialized FileDescriptorSet
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::string data;
};

struct ChunkIndex {
  std::uint64_t message_start_time_ns = 0, message_end_time_ns = 0;
  std::uint64_t chunk_start_offset = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> file offset
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time_ns = 0, message_end_time_ns = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

// CRC-32 (the zlib polynomial) of `size` bytes, continuing from `crc` (0 to start).
std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t size);

}  // namespace coopnav::record
