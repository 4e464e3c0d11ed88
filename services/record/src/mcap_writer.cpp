#include "coopnav/services/record/mcap_writer.hpp"

#include <unistd.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "coopnav/services/record/mcap_reader.hpp"
#include "records.hpp"

namespace coopnav::record {

using detail::append_record;
using detail::Out;

struct McapWriter::Resume {
  std::uint64_t truncate_at = 0;
  std::uint32_t data_crc = 0;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  Statistics statistics;
  // The last chunk's MessageIndex records, written again after it.
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> last_chunk_messages;
};

McapWriter::McapWriter(const std::string& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw McapError(path + ": cannot create: " + std::strerror(errno));
  std::string b(kMagic);
  std::string header;
  Out(header).str(options_.profile).str(options_.library);
  append_record(b, Opcode::header, header);
  try {
    put(b);
    if (std::fflush(file_) != 0) fail("write failed");
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

McapWriter::McapWriter(const std::string& path, const Resume& r) : path_(path) {
  file_ = std::fopen(path.c_str(), "r+b");
  if (file_ == nullptr) throw McapError(path + ": cannot open for recovery: " + std::strerror(errno));
  if (::ftruncate(fileno(file_), static_cast<off_t>(r.truncate_at)) != 0) fail("cannot truncate");
  if (std::fseek(file_, static_cast<long>(r.truncate_at), SEEK_SET) != 0) fail("cannot seek");
  offset_ = r.truncate_at;
  data_crc_ = r.data_crc;
  schemas_ = r.schemas;
  channels_ = r.channels;
  schema_written_.assign(schemas_.size(), true);
  channel_written_.assign(channels_.size(), true);
  chunk_indexes_ = r.chunk_indexes;
  statistics_ = r.statistics;
  if (!chunk_indexes_.empty()) {  // the last chunk's MessageIndex records
    ChunkIndex& last = chunk_indexes_.back();
    last.message_index_offsets.clear();
    std::string b;
    for (const auto& [channel, entries] : r.last_chunk_messages) {
      last.message_index_offsets[channel] = offset_ + b.size();
      std::string content;
      Out o(content);
      o.u16(channel).u32(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, off] : entries) o.u64(t).u64(off);
      append_record(b, Opcode::message_index, content);
    }
    last.message_index_length = b.size();
    put(b);
  }
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coopnav record: %s\n", e.what());
  }
  if (file_ != nullptr) std::fclose(file_);
}

void McapWriter::fail(const std::string& what) {
  const std::string reason = std::strerror(errno);
  broken_ = true;
  throw McapError(path_ + ": " + what + ": " + reason);
}

void McapWriter::check_open() const {
  if (broken_) throw McapError(path_ + ": an earlier write failed");
  if (closed_) throw McapError(path_ + ": the writer is closed");
}

void McapWriter::put(const std::string& bytes) {
  if (bytes.empty()) return;
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("write failed");
  data_crc_ = crc32(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
  stats_.file_bytes = offset_;
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  check_open();
  if (schemas_.size() >= 0xFFFF) throw McapError(path_ + ": more than 65535 schemas");
  schemas_.push_back(Schema{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data});
  schema_written_.push_back(false);
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  check_open();
  if (schema_id > schemas_.size()) throw std::invalid_argument("add_channel: unknown schema id");
  if (channels_.size() >= 0xFFFF) throw McapError(path_ + ": more than 65535 channels");
  channels_.push_back(Channel{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic,
                              message_encoding, metadata});
  channel_written_.push_back(false);
  return channels_.back().id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, const void* data, std::size_t size) {
  check_open();
  if (channel_id == 0 || channel_id > channels_.size())
    throw std::invalid_argument("McapWriter::write: unknown channel " + std::to_string(channel_id));
  if (chunk_messages_ > 0 && options_.chunk_duration_ns > 0 &&
      (log_time_ns >= chunk_start_ns_ + options_.chunk_duration_ns || log_time_ns < chunk_start_ns_))
    close_chunk();
  const Channel& ch = channels_[channel_id - 1];
  if (ch.schema_id != 0 && !schema_written_[ch.schema_id - 1]) {
    append_record(chunk_, Opcode::schema, detail::encode(schemas_[ch.schema_id - 1]));
    schema_written_[ch.schema_id - 1] = true;
  }
  if (!channel_written_[channel_id - 1]) {
    append_record(chunk_, Opcode::channel, detail::encode(ch));
    channel_written_[channel_id - 1] = true;
  }
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  std::string m;
  m.reserve(22 + size);
  Out(m).u16(channel_id).u32(sequence).u64(log_time_ns).u64(publish_time_ns);
  m.append(static_cast<const char*>(data), size);
  append_record(chunk_, Opcode::message, m);
  if (chunk_messages_ == 0 || log_time_ns < chunk_start_ns_) chunk_start_ns_ = log_time_ns;
  if (chunk_messages_ == 0 || log_time_ns > chunk_end_ns_) chunk_end_ns_ = log_time_ns;
  ++chunk_messages_;

  Statistics& s = statistics_;
  if (s.message_count == 0 || log_time_ns < s.message_start_time_ns) s.message_start_time_ns = log_time_ns;
  if (s.message_count == 0 || log_time_ns > s.message_end_time_ns) s.message_end_time_ns = log_time_ns;
  ++s.message_count;
  ++s.channel_message_counts[channel_id];
  ++stats_.messages;
  stats_.message_bytes += size;
  if (chunk_.size() >= options_.chunk_size_bytes) close_chunk();
}

void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  std::string compressed;
  if (options_.compression == Compression::zstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(),
                                        options_.zstd_level);
    if (ZSTD_isError(n)) throw McapError(path_ + ": zstd: " + ZSTD_getErrorName(n));
    compressed.resize(n);
  }
  const std::string& records = options_.compression == Compression::zstd ? compressed : chunk_;
  ChunkIndex index;
  index.message_start_time_ns = chunk_start_ns_;
  index.message_end_time_ns = chunk_end_ns_;
  index.chunk_start_offset = offset_;
  index.compression = std::string(to_string(options_.compression));
  index.compressed_size = records.size();
  index.uncompressed_size = chunk_.size();

  std::string b;
  std::string head;
  Out(head)
      .u64(chunk_start_ns_)
      .u64(chunk_end_ns_)
      .u64(chunk_.size())
      .u32(crc32(0, chunk_.data(), chunk_.size()))
      .str(index.compression)
      .u64(records.size());
  Out(b)
      .u8(static_cast<std::uint8_t>(Opcode::chunk))
      .u64(head.size() + records.size())
      .raw(head)
      .raw(records);
  index.chunk_length = b.size();
  for (const auto& [channel, entries] : chunk_index_) {
    index.message_index_offsets[channel] = offset_ + b.size();
    std::string content;
    Out o(content);
    o.u16(channel).u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) o.u64(t).u64(off);
    append_record(b, Opcode::message_index, content);
  }
  index.message_index_length = b.size() - index.chunk_length;
  put(b);
  if (std::fflush(file_) != 0) fail("write failed");
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;
  ++stats_.chunks;
  chunk_.clear();
  chunk_index_.clear();
  chunk_messages_ = 0;
}

void McapWriter::flush() {
  check_open();
  close_chunk();
  if (std::fflush(file_) != 0) fail("write failed");
}

void McapWriter::close() {
  if (closed_ || broken_) return;
  closed_ = true;  // a failure below is reported once, not again by the destructor
  close_chunk();
  std::string b;
  std::string data_end;
  Out(data_end).u32(data_crc_);
  append_record(b, Opcode::data_end, data_end);
  const std::uint64_t summary_start = offset_ + b.size();

  // The summary, grouped by opcode; each group's place for the SummaryOffset records.
  std::string summary, offsets;
  auto group = [&](Opcode op, auto&& emit) {
    const std::size_t start = summary.size();
    emit();
    if (summary.size() == start) return;
    Out(offsets).u8(static_cast<std::uint8_t>(Opcode::summary_offset)).u64(17);
    Out(offsets).u8(static_cast<std::uint8_t>(op)).u64(summary_start + start).u64(summary.size() - start);
  };
  std::uint16_t schema_count = 0;
  group(Opcode::schema, [&] {
    for (std::size_t i = 0; i < schemas_.size(); ++i) {
      if (!schema_written_[i]) continue;
      append_record(summary, Opcode::schema, detail::encode(schemas_[i]));
      ++schema_count;
    }
  });
  std::uint32_t channel_count = 0;
  group(Opcode::channel, [&] {
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      if (!channel_written_[i]) continue;
      append_record(summary, Opcode::channel, detail::encode(channels_[i]));
      ++channel_count;
    }
  });
  statistics_.schema_count = schema_count;
  statistics_.channel_count = channel_count;
  statistics_.chunk_count = static_cast<std::uint32_t>(chunk_indexes_.size());
  group(Opcode::statistics, [&] { append_record(summary, Opcode::statistics, detail::encode(statistics_)); });
  group(Opcode::chunk_index, [&] {
    for (const ChunkIndex& c : chunk_indexes_) append_record(summary, Opcode::chunk_index, detail::encode(c));
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  std::string tail = summary + offsets;
  Out(tail)
      .u8(static_cast<std::uint8_t>(Opcode::footer))
      .u64(20)
      .u64(summary_start)
      .u64(summary_offset_start);
  Out(tail).u32(crc32(0, tail.data(), tail.size())).raw(kMagic);
  b += tail;
  put(b);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fflush(f) != 0) {
    const int e = errno;
    std::fclose(f);
    errno = e;
    fail("write failed");
  }
  if (std::fclose(f) != 0) fail("close failed");
}

McapWriter::Recovered McapWriter::recover(const std::string& path) {
  const ReadResult r = read_mcap(path);
  Recovered out;
  if (r.complete) {
    out.had_summary = true;
    out.chunks = r.chunks.size();
    out.messages = r.statistics.message_count;
    return out;
  }
  if (r.header_end == 0) throw McapError(path + ": no complete Header record: nothing to recover");
  Resume resume;
  if (r.chunks.empty()) {
    resume.truncate_at = r.header_end;
    resume.data_crc = r.header_crc;
  } else {
    const ChunkScan& last = r.chunks.back();
    resume.truncate_at = last.index.chunk_start_offset + last.index.chunk_length;
    resume.data_crc = last.data_crc_after;
    resume.last_chunk_messages = last.messages;
  }
  // Ids as this writer gives them: 1, 2, ...
  for (const auto& [id, s] : r.schemas) {
    if (id != resume.schemas.size() + 1) throw McapError(path + ": schema ids are not 1..n: not recoverable");
    resume.schemas.push_back(s);
  }
  for (const auto& [id, c] : r.channels) {
    if (id != resume.channels.size() + 1)
      throw McapError(path + ": channel ids are not 1..n: not recoverable");
    resume.channels.push_back(c);
  }
  Statistics& s = resume.statistics;
  for (const ChunkScan& c : r.chunks) {
    resume.chunk_indexes.push_back(c.index);
    for (const auto& [channel, entries] : c.messages) {
      for (const auto& [t, off] : entries) {
        (void)off;
        if (s.message_count == 0 || t < s.message_start_time_ns) s.message_start_time_ns = t;
        if (s.message_count == 0 || t > s.message_end_time_ns) s.message_end_time_ns = t;
        ++s.message_count;
        ++s.channel_message_counts[channel];
      }
    }
  }
  out.chunks = r.chunks.size();
  out.messages = s.message_count;
  out.dropped_bytes = r.file_size - resume.truncate_at;
  McapWriter w(path, resume);
  w.close();
  return out;
}

}  // namespace coopnav::record
