// McapWriter: an indexed MCAP file written as messages come. Messages go into Chunks
// (zstd-compressed by default, each with the CRC of its uncompressed records), every Chunk is
// followed by one MessageIndex per channel in it and is handed to the system at once, so that
// a killed recorder loses at most the chunk it was filling. close() writes DataEnd (with the
// data section's CRC), the summary (Schema and Channel copies, Statistics, ChunkIndex records,
// grouped by opcode), the SummaryOffset records and the Footer (with the summary's CRC).
// Every failed write throws McapError with the system's reason; nothing is silently lost.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "coopnav/services/record/mcap.hpp"

namespace coopnav::record {

struct WriterOptions {
  Compression compression = Compression::zstd;
  int zstd_level = 3;
  std::size_t chunk_size_bytes = 1 << 20;  // a chunk is closed once its records reach this size
  std::uint64_t chunk_duration_ns = 0;     // ... or when it spans this much log time (0: no limit)
  std::string profile;                     // the Header's profile ("" : none of the well-known ones)
  std::string library = "coopnav-record";  // the Header's library
};

// What has been written so far.
struct WriterStats {
  std::uint64_t messages = 0;
  std::uint64_t message_bytes = 0;  // payload bytes handed to write()
  std::uint64_t chunks = 0;
  std::uint64_t file_bytes = 0;  // bytes handed to the system
};

class McapWriter {
 public:
  // Creates (truncates) `path` and writes the magic and the Header. Throws McapError.
  McapWriter(const std::string& path, WriterOptions options = {});
  // Closes the file if close() was not called; an error then is printed to stderr, as a
  // destructor cannot throw. Call close() to have it thrown.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids start at 1. The records go into the data section before the first message using them.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata);

  // Throws std::invalid_argument for an unknown channel, McapError when the file cannot be written.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, const void* data, std::size_t size);
  // Closes the open chunk (if any) and hands the file to the system.
  void flush();
  // The rest of the file: the open chunk, DataEnd, summary, footer. Idempotent.
  void close();

  const WriterStats& stats() const { return stats_; }
  const std::string& path() const { return path_; }

  // Finishes a file whose writer was killed: keeps every complete chunk (and the records
  // before the first one), drops what follows, and writes the MessageIndex of the last chunk,
  // DataEnd, summary and footer anew. Returns what the file holds afterwards. Throws McapError.
  struct Recovered {
    std::uint64_t chunks = 0, messages = 0;
    std::uint64_t dropped_bytes = 0;  // the cut-off tail
    bool had_summary = false;         // the file was already complete (left as it was)
  };
  static Recovered recover(const std::string& path);

 private:
  struct Resume;
  McapWriter(const std::string& path, const Resume& resume);
  void put(const std::string& bytes);  // to the file, with the data CRC
  void close_chunk();
  void check_open() const;
  [[noreturn]] void fail(const std::string& what);  // marks the writer broken, throws

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  bool broken_ = false;         // a write failed: nothing more is written
  std::uint64_t offset_ = 0;    // bytes written
  std::uint32_t data_crc_ = 0;  // of every byte so far, up to DataEnd

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<bool> schema_written_, channel_written_;

  // The open chunk: its records, and each channel's (log time, offset in the records).
  std::string chunk_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::uint64_t chunk_messages_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;

  std::vector<ChunkIndex> chunk_indexes_;
  Statistics statistics_;
  WriterStats stats_;
};

}  // namespace coopnav::record
