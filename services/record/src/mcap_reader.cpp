#include "coopnav/services/record/mcap_reader.hpp"

#include <sys/stat.h>
#include <zstd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "records.hpp"

namespace coopnav::record {
namespace {

using detail::In;

const char* record_name(std::uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::header:
      return "Header";
    case Opcode::footer:
      return "Footer";
    case Opcode::schema:
      return "Schema";
    case Opcode::channel:
      return "Channel";
    case Opcode::message:
      return "Message";
    case Opcode::chunk:
      return "Chunk";
    case Opcode::message_index:
      return "MessageIndex";
    case Opcode::chunk_index:
      return "ChunkIndex";
    case Opcode::attachment:
      return "Attachment";
    case Opcode::attachment_index:
      return "AttachmentIndex";
    case Opcode::statistics:
      return "Statistics";
    case Opcode::metadata:
      return "Metadata";
    case Opcode::metadata_index:
      return "MetadataIndex";
    case Opcode::summary_offset:
      return "SummaryOffset";
    case Opcode::data_end:
      return "DataEnd";
  }
  return "unknown";
}

std::string at(std::uint64_t offset) { return " at byte " + std::to_string(offset); }

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_file(const std::string& path, std::uint64_t& size) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw McapError(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fileno(f.get()), &st) != 0) throw McapError(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw McapError(path + ": not a regular file");
  size = static_cast<std::uint64_t>(st.st_size);
  return f;
}

Message decode_message(std::string_view content, std::uint64_t offset) {
  In in(content, "Message", offset);
  Message m;
  m.channel_id = in.u16();
  m.sequence = in.u32();
  m.log_time_ns = in.u64();
  m.publish_time_ns = in.u64();
  m.data = std::string(in.rest());
  return m;
}

// The streaming reader's state over one file.
class Stream {
 public:
  Stream(const std::string& path, const MessageHandler& on_message) : path_(path), on_message_(on_message) {
    file_ = open_file(path, r_.file_size);
  }

  ReadResult run() {
    std::string magic;
    if (!read(magic, 8)) return cut("the file is shorter than the magic");
    if (magic != kMagic) fail("not an MCAP file (bad magic)", 0);
    bool first = true;
    std::string content;
    while (true) {
      const std::uint64_t start = offset_;
      const std::uint32_t crc_before = crc_;
      std::string head;
      if (!read(head, 9)) {
        return cut(head.empty() ? "the file ends at byte " + std::to_string(start) + " without " +
                                      (r_.data_end ? "a Footer" : "a DataEnd record")
                                : "a record header" + at(start) + " is cut");
      }
      const auto op = static_cast<std::uint8_t>(head[0]);
      const std::uint64_t len = In(std::string_view(head).substr(1), "record", start).u64();
      if (op == 0) fail("record with opcode 0", start);
      if (len > r_.file_size - offset_) {
        return cut(std::string("a ") + record_name(op) + " record of " + std::to_string(len) + " bytes" +
                   at(start) + " is cut after " + std::to_string(r_.file_size - offset_) + " bytes");
      }
      const bool footer = static_cast<Opcode>(op) == Opcode::footer;
      if (!read(content, len, !footer)) return cut("read error");
      if (first) {
        if (static_cast<Opcode>(op) != Opcode::header) fail("the first record is not a Header", start);
        first = false;
        r_.header_end = offset_;
        r_.header_crc = crc_;
        continue;
      }
      if (footer) return finish(content, start);
      if (r_.data_end) {
        summary_record(op, content, start);
      } else {
        data_record(op, content, start, crc_before);
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what, std::uint64_t offset) const {
    throw McapError(path_ + ": " + what + at(offset));
  }

  ReadResult cut(const std::string& what) {
    r_.truncated = true;
    r_.truncation = what;
    return std::move(r_);
  }

  // Reads n bytes (false at the end of the file), updating the CRCs unless told not to.
  bool read(std::string& into, std::uint64_t n, bool crc = true) {
    into.resize(n);
    const std::size_t got = n == 0 ? 0 : std::fread(into.data(), 1, n, file_.get());
    if (got != n) {
      if (std::ferror(file_.get())) throw McapError(path_ + ": read failed: " + std::strerror(errno));
      into.resize(got);
      offset_ += got;
      return false;
    }
    offset_ += n;
    if (crc) {
      crc_ = crc32(crc_, into.data(), n);
      if (r_.data_end) summary_crc_ = crc32(summary_crc_, into.data(), n);
    }
    return true;
  }

  void deliver(std::string_view content, std::uint64_t offset) {
    Message m = decode_message(content, offset);
    const auto ch = r_.channels.find(m.channel_id);
    if (ch == r_.channels.end())
      fail("a Message on channel " + std::to_string(m.channel_id) + ", which no Channel record defined",
           offset);
    Statistics& s = r_.statistics;
    if (s.message_count == 0 || m.log_time_ns < s.message_start_time_ns)
      s.message_start_time_ns = m.log_time_ns;
    if (s.message_count == 0 || m.log_time_ns > s.message_end_time_ns) s.message_end_time_ns = m.log_time_ns;
    ++s.message_count;
    ++s.channel_message_counts[m.channel_id];
    if (on_message_) on_message_(m, ch->second);
  }

  void definition(std::uint8_t op, std::string_view content, std::uint64_t offset) {
    if (static_cast<Opcode>(op) == Opcode::schema) {
      Schema s = detail::decode_schema(content, offset);
      r_.schemas[s.id] = std::move(s);
    } else {
      Channel c = detail::decode_channel(content, offset);
      if (c.schema_id != 0 && r_.schemas.count(c.schema_id) == 0)
        fail("Channel " + std::to_string(c.id) + " names schema " + std::to_string(c.schema_id) +
                 ", which no Schema record defined",
             offset);
      r_.channels[c.id] = std::move(c);
    }
  }

  void data_record(std::uint8_t op, const std::string& content, std::uint64_t start,
                   std::uint32_t crc_before) {
    switch (static_cast<Opcode>(op)) {
      case Opcode::schema:
      case Opcode::channel:
        definition(op, content, start);
        break;
      case Opcode::message:
        deliver(content, start);
        break;
      case Opcode::chunk:
        chunk(content, start);
        break;
      case Opcode::message_index:
        if (!r_.chunks.empty() && last_chunk_open_) {
          ChunkIndex& idx = r_.chunks.back().index;
          idx.message_index_offsets[In(content, "MessageIndex", start).u16()] = start;
          idx.message_index_length += 9 + content.size();
        }
        break;
      case Opcode::data_end: {
        const std::uint32_t declared = In(content, "DataEnd", start).u32();
        if (declared != 0 && declared != crc_before)
          fail("the data section's CRC does not match (the file is corrupt)", start);
        r_.data_end = true;
        summary_start_ = offset_;
        break;
      }
      case Opcode::header:
      case Opcode::footer:
        fail(std::string("a second ") + record_name(op) + " record", start);
      default:
        break;  // attachments, metadata, private records: not ours to read
    }
    if (static_cast<Opcode>(op) != Opcode::message_index)
      last_chunk_open_ = static_cast<Opcode>(op) == Opcode::chunk;
  }

  void chunk(const std::string& content, std::uint64_t start) {
    In in(content, "Chunk", start);
    ChunkScan scan;
    ChunkIndex& idx = scan.index;
    idx.message_start_time_ns = in.u64();
    idx.message_end_time_ns = in.u64();
    idx.uncompressed_size = in.u64();
    const std::uint32_t crc = in.u32();
    idx.compression = in.str();
    const std::uint64_t n = in.u64();
    const std::string_view records = in.take(n);
    idx.chunk_start_offset = start;
    idx.chunk_length = 9 + content.size();
    idx.compressed_size = n;
    if (idx.uncompressed_size > (std::uint64_t{1} << 32)) fail("a Chunk claims more than 4 GiB", start);
    std::string plain;
    if (idx.compression.empty()) {
      if (n != idx.uncompressed_size) fail("an uncompressed Chunk whose sizes differ", start);
      plain = std::string(records);
    } else if (idx.compression == "zstd") {
      // The frame tells its size: a corrupt size field allocates nothing.
      const unsigned long long frame = ZSTD_getFrameContentSize(records.data(), records.size());
      if (frame == ZSTD_CONTENTSIZE_ERROR) fail("a Chunk whose records are not a zstd frame", start);
      if (frame != ZSTD_CONTENTSIZE_UNKNOWN && frame != idx.uncompressed_size)
        fail("a Chunk whose zstd frame is not of the size the Chunk claims", start);
      plain.resize(idx.uncompressed_size);
      const std::size_t got = ZSTD_decompress(plain.data(), plain.size(), records.data(), records.size());
      if (ZSTD_isError(got))
        fail(std::string("a Chunk that zstd cannot decompress (") + ZSTD_getErrorName(got) + ")", start);
      if (got != idx.uncompressed_size) fail("a Chunk whose records are not of the size it claims", start);
    } else {
      fail("a Chunk compressed with '" + idx.compression + "' (this reader knows zstd and none)", start);
    }
    if (crc != 0 && crc32(0, plain.data(), plain.size()) != crc)
      fail("a Chunk whose CRC does not match its records (the file is corrupt)", start);
    std::uint64_t pos = 0;
    while (pos < plain.size()) {
      if (plain.size() - pos < 9) fail("a Chunk whose last record header is cut", start);
      const auto op = static_cast<std::uint8_t>(plain[pos]);
      const std::uint64_t len = In(std::string_view(plain).substr(pos + 1, 8), "Chunk", start).u64();
      if (len > plain.size() - pos - 9)
        fail(std::string("a ") + record_name(op) + " record overrunning its Chunk", start);
      const std::string_view inner = std::string_view(plain).substr(pos + 9, len);
      switch (static_cast<Opcode>(op)) {
        case Opcode::schema:
        case Opcode::channel:
          definition(op, inner, start);
          break;
        case Opcode::message: {
          const std::uint64_t t =
              In(inner.substr(std::min<std::size_t>(inner.size(), 6)), "Message", start).u64();
          scan.messages[In(inner, "Message", start).u16()].emplace_back(t, pos);
          deliver(inner, start);
          break;
        }
        default:
          fail(std::string("a ") + record_name(op) + " record inside a Chunk", start);
      }
      pos += 9 + len;
    }
    scan.data_crc_after = crc_;
    r_.chunks.push_back(std::move(scan));
  }

  void summary_record(std::uint8_t op, const std::string& content, std::uint64_t start) {
    if (static_cast<Opcode>(op) == Opcode::statistics) {
      const Statistics s = detail::decode_statistics(content, start);
      if (s.message_count != r_.statistics.message_count)
        fail("Statistics count " + std::to_string(s.message_count) + " messages, the file holds " +
                 std::to_string(r_.statistics.message_count),
             start);
    }
  }

  ReadResult finish(const std::string& content, std::uint64_t start) {
    In in(content, "Footer", start);
    const std::uint64_t summary_start = in.u64();
    in.u64();
    const std::uint32_t summary_crc = in.u32();
    if (!r_.data_end) fail("a Footer before the DataEnd record", start);
    if (summary_start != 0 && summary_start != summary_start_)
      fail("a Footer whose summary_start does not follow the DataEnd record", start);
    summary_crc_ = crc32(summary_crc_, content.data(), 16);
    if (summary_crc != 0 && summary_crc != summary_crc_)
      fail("the summary's CRC does not match (the file is corrupt)", start);
    std::string magic;
    if (!read(magic, 8)) return cut("the closing magic is cut");
    if (magic != kMagic) fail("bad closing magic", offset_ - 8);
    r_.complete = true;
    return std::move(r_);
  }

  std::string path_;
  const MessageHandler& on_message_;
  File file_;
  ReadResult r_;
  std::uint64_t offset_ = 0, summary_start_ = 0;
  std::uint32_t crc_ = 0, summary_crc_ = 0;
  bool last_chunk_open_ = false;  // MessageIndex records still follow the last chunk
};

}  // namespace

ReadResult read_mcap(const std::string& path, const MessageHandler& on_message) {
  return Stream(path, on_message).run();
}

Summary read_summary(const std::string& path) {
  std::uint64_t size = 0;
  File f = open_file(path, size);
  constexpr std::uint64_t kFooter = 9 + 20;
  auto read_at = [&](std::uint64_t offset, std::uint64_t n) {
    std::string b(n, '\0');
    if (std::fseek(f.get(), static_cast<long>(offset), SEEK_SET) != 0 ||
        std::fread(b.data(), 1, n, f.get()) != n)
      throw McapError(path + ": read failed" + at(offset));
    return b;
  };
  const std::string no_summary =
      path + ": no summary (a recording cut by a kill? `coopnav record --recover FILE` writes it)";
  if (size < 2 * kMagic.size() + 9 + kFooter || read_at(0, 8) != kMagic) {
    if (size >= 8 && read_at(0, 8) != kMagic) throw McapError(path + ": not an MCAP file (bad magic)");
    throw McapError(no_summary);
  }
  if (read_at(size - 8, 8) != kMagic) throw McapError(no_summary);
  const std::uint64_t footer_at = size - 8 - kFooter;
  const std::string footer = read_at(footer_at, kFooter);
  In fin(footer, "Footer", footer_at);
  if (fin.u8() != static_cast<std::uint8_t>(Opcode::footer) || fin.u64() != 20)
    throw McapError(path + ": no Footer before the closing magic");
  const std::uint64_t summary_start = fin.u64(), offsets_start = fin.u64();
  const std::uint32_t crc = fin.u32();
  if (summary_start == 0) throw McapError(path + ": the file has no summary section");
  if (summary_start > footer_at || offsets_start > footer_at ||
      (offsets_start != 0 && offsets_start < summary_start))
    throw McapError(path + ": a Footer pointing outside the file" + at(footer_at));
  const std::string summary = read_at(summary_start, footer_at - summary_start);
  if (crc != 0) {
    std::uint32_t c = crc32(0, summary.data(), summary.size());
    c = crc32(c, footer.data(), 9 + 16);
    if (c != crc) throw McapError(path + ": the summary's CRC does not match (the file is corrupt)");
  }
  Summary out;
  out.summary_crc = crc;
  const std::uint64_t end = (offsets_start != 0 ? offsets_start : footer_at) - summary_start;
  std::uint64_t pos = 0;
  while (pos < end) {
    const std::uint64_t offset = summary_start + pos;
    if (end - pos < 9) throw McapError(path + ": a cut record in the summary" + at(offset));
    In h(std::string_view(summary).substr(pos, 9), "summary", offset);
    const std::uint8_t op = h.u8();
    const std::uint64_t len = h.u64();
    if (len > end - pos - 9) throw McapError(path + ": a summary record overruns the summary" + at(offset));
    const std::string_view content = std::string_view(summary).substr(pos + 9, len);
    switch (static_cast<Opcode>(op)) {
      case Opcode::schema: {
        Schema s = detail::decode_schema(content, offset);
        out.schemas[s.id] = std::move(s);
        break;
      }
      case Opcode::channel: {
        Channel c = detail::decode_channel(content, offset);
        out.channels[c.id] = std::move(c);
        break;
      }
      case Opcode::statistics:
        out.statistics = detail::decode_statistics(content, offset);
        break;
      case Opcode::chunk_index:
        out.chunk_indexes.push_back(detail::decode_chunk_index(content, offset));
        break;
      default:
        break;
    }
    pos += 9 + len;
  }
  return out;
}

}  // namespace coopnav::record
