#include "records.hpp"

#include <zlib.h>

namespace coopnav::record {

std::string_view to_string(Compression c) { return c == Compression::zstd ? "zstd" : ""; }

std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t size) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (size > 0) {  // zlib takes uInt lengths
    const uInt n = size > (1u << 30) ? (1u << 30) : static_cast<uInt>(size);
    c = ::crc32(c, p, n);
    p += n;
    size -= n;
  }
  return static_cast<std::uint32_t>(c);
}

namespace detail {

std::string encode(const Schema& s) {
  std::string b;
  Out(b).u16(s.id).str(s.name).str(s.encoding).str(s.data);
  return b;
}

std::string encode(const Channel& c) {
  std::string b;
  Out(b).u16(c.id).u16(c.schema_id).str(c.topic).str(c.message_encoding).string_map(c.metadata);
  return b;
}

std::string encode(const ChunkIndex& c) {
  std::string b;
  Out(b)
      .u64(c.message_start_time_ns)
      .u64(c.message_end_time_ns)
      .u64(c.chunk_start_offset)
      .u64(c.chunk_length)
      .u16_u64_map(c.message_index_offsets)
      .u64(c.message_index_length)
      .str(c.compression)
      .u64(c.compressed_size)
      .u64(c.uncompressed_size);
  return b;
}

std::string encode(const Statistics& s) {
  std::string b;
  Out(b)
      .u64(s.message_count)
      .u16(s.schema_count)
      .u32(s.channel_count)
      .u32(s.attachment_count)
      .u32(s.metadata_count)
      .u32(s.chunk_count)
      .u64(s.message_start_time_ns)
      .u64(s.message_end_time_ns)
      .u16_u64_map(s.channel_message_counts);
  return b;
}

Schema decode_schema(std::string_view content, std::uint64_t offset) {
  In in(content, "Schema", offset);
  Schema s;
  s.id = in.u16();
  s.name = in.str();
  s.encoding = in.str();
  s.data = in.str();
  if (s.id == 0) throw McapError("Schema record at byte " + std::to_string(offset) + ": id 0 is reserved");
  return s;
}

Channel decode_channel(std::string_view content, std::uint64_t offset) {
  In in(content, "Channel", offset);
  Channel c;
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str();
  c.message_encoding = in.str();
  c.metadata = in.string_map();
  return c;
}

ChunkIndex decode_chunk_index(std::string_view content, std::uint64_t offset) {
  In in(content, "ChunkIndex", offset);
  ChunkIndex c;
  c.message_start_time_ns = in.u64();
  c.message_end_time_ns = in.u64();
  c.chunk_start_offset = in.u64();
  c.chunk_length = in.u64();
  c.message_index_offsets = in.u16_u64_map();
  c.message_index_length = in.u64();
  c.compression = in.str();
  c.compressed_size = in.u64();
  c.uncompressed_size = in.u64();
  return c;
}

Statistics decode_statistics(std::string_view content, std::uint64_t offset) {
  In in(content, "Statistics", offset);
  Statistics s;
  s.message_count = in.u64();
  s.schema_count = in.u16();
  s.channel_count = in.u32();
  s.attachment_count = in.u32();
  s.metadata_count = in.u32();
  s.chunk_count = in.u32();
  s.message_start_time_ns = in.u64();
  s.message_end_time_ns = in.u64();
  s.channel_message_counts = in.u16_u64_map();
  return s;
}

}  // namespace detail
}  // namespace coopnav::record
