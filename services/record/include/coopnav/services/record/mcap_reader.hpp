// Reading MCAP files: read_mcap() streams every record from the start (the way a file cut
// by a kill is read: every complete chunk is delivered and the cut is reported, not thrown),
// read_summary() opens the summary from the footer (the indexed way: schemas, channels,
// statistics and chunk indexes without reading the data). Corrupt content (bad magic, a
// chunk's CRC, a record that overruns its chunk, an unknown compression, a message on an
// unknown channel, a data or summary CRC) throws McapError naming what and the byte offset.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "coopnav/services/record/mcap.hpp"

namespace coopnav::record {

// A complete chunk as found in the data section, with the index that the reader built from
// its records (channel -> (log time, offset in the uncompressed records)).
struct ChunkScan {
  ChunkIndex index;  // message_index_offsets / _length: the MessageIndex records found after it
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> messages;
  std::uint32_t data_crc_after = 0;  // CRC of the file's bytes up to the chunk's end
};

struct ReadResult {
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  Statistics statistics;          // counted while reading (the file's own, when present, is checked)
  std::vector<ChunkScan> chunks;  // every complete chunk, in file order
  bool data_end = false;          // the DataEnd record was read
  bool complete = false;          // ... and the summary, the footer and the closing magic
  bool truncated = false;         // the file ends inside a record (a killed writer)
  std::string truncation;         // what was cut, for a message
  std::uint64_t file_size = 0;
  std::uint64_t header_end = 0;  // the end of the Header record (0: the file has none)
  std::uint32_t header_crc = 0;  // CRC of the bytes up to header_end
};

using MessageHandler = std::function<void(const Message&, const Channel&)>;

// Streams `path` from the start; every message (in file order) goes to `on_message`.
ReadResult read_mcap(const std::string& path, const MessageHandler& on_message = {});

struct Summary {
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  Statistics statistics;
  std::vector<ChunkIndex> chunk_indexes;
  std::uint32_t summary_crc = 0;
};

// The summary section through the footer; throws McapError when the file has none (e.g. a
// recording cut by a kill: `coopnav record --recover` writes it) or when it is corrupt.
Summary read_summary(const std::string& path);

}  // namespace coopnav::record
