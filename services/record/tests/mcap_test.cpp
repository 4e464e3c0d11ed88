// The MCAP writer and reader on files: round trip, indexes and summary, CRCs, a file cut in a
// chunk (by truncation and by a SIGKILL of the writing process) and its recovery, a write
// error (/dev/full), and corrupt input, which is refused with a clear error, never a crash.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "coopnav/services/record/mcap_reader.hpp"
#include "coopnav/services/record/mcap_writer.hpp"

namespace coopnav::record {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/mcap_" + std::to_string(::getpid()) + "_" + name + ".mcap";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::uint64_t le64(const std::string& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

// A payload that tells which message it is: channel, index, and some bulk.
std::string payload(int channel, int i) {
  return "c" + std::to_string(channel) + "/m" + std::to_string(i) + "/" +
         std::string(static_cast<std::size_t>(i % 97), 'x');
}

constexpr int kChannels = 3;
constexpr std::uint64_t kT0 = 1'400'000'000'000'000'000ULL;

// n messages per channel, round robin, 10 ms apart; publish time 1 ms before log time.
WriterStats write_file(const std::string& path, int n, WriterOptions o = {}) {
  McapWriter w(path, o);
  const std::uint16_t schema = w.add_schema("test.Payload", "protobuf", std::string("\x0a\x03x.y", 5));
  std::vector<std::uint16_t> ch;
  for (int c = 0; c < kChannels; ++c)
    ch.push_back(w.add_channel(schema, "coopnav/test" + std::to_string(c), "protobuf",
                               {{"vehicle", "v" + std::to_string(c)}, {"subject", ""}}));
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < kChannels; ++c) {
      const std::string p = payload(c, i);
      const std::uint64_t t = kT0 + static_cast<std::uint64_t>(i * kChannels + c) * 10'000'000ULL;
      w.write(ch[static_cast<std::size_t>(c)], static_cast<std::uint32_t>(i), t, t - 1'000'000, p.data(),
              p.size());
    }
  }
  w.close();
  return w.stats();
}

std::vector<Message> read_all(const std::string& path, ReadResult* result = nullptr) {
  std::vector<Message> out;
  ReadResult r = read_mcap(path, [&](const Message& m, const Channel&) { out.push_back(m); });
  if (result) *result = std::move(r);
  return out;
}

TEST(Mcap, KnownCrc32) {
  EXPECT_EQ(crc32(0, "123456789", 9), 0xCBF43926u);  // the CRC-32 check value
}

TEST(Mcap, RoundTripKeepsEveryMessageAndField) {
  for (const Compression c : {Compression::zstd, Compression::none}) {
    const std::string path = temp_path(c == Compression::zstd ? "roundtrip_zstd" : "roundtrip_none");
    WriterOptions o;
    o.compression = c;
    o.chunk_size_bytes = 8 * 1024;
    const WriterStats stats = write_file(path, 500, o);
    EXPECT_EQ(stats.messages, 1500u);
    EXPECT_GT(stats.chunks, 3u);
    EXPECT_EQ(stats.file_bytes, std::filesystem::file_size(path));

    std::vector<Message> got;
    std::vector<Channel> channel_of;
    const ReadResult r = read_mcap(path, [&](const Message& m, const Channel& ch) {
      got.push_back(m);
      channel_of.push_back(ch);
    });
    EXPECT_TRUE(r.complete);
    EXPECT_FALSE(r.truncated);
    ASSERT_EQ(got.size(), 1500u);
    for (std::size_t k = 0; k < got.size(); ++k) {
      const int i = static_cast<int>(k) / kChannels, c = static_cast<int>(k) % kChannels;
      const std::uint64_t t = kT0 + k * 10'000'000ULL;
      EXPECT_EQ(got[k].data, payload(c, i));
      EXPECT_EQ(got[k].log_time_ns, t);
      EXPECT_EQ(got[k].publish_time_ns, t - 1'000'000);
      EXPECT_EQ(got[k].sequence, static_cast<std::uint32_t>(i));
      EXPECT_EQ(channel_of[k].topic, "coopnav/test" + std::to_string(c));
      EXPECT_EQ(channel_of[k].metadata.at("vehicle"), "v" + std::to_string(c));
    }
    ASSERT_EQ(r.schemas.size(), 1u);
    EXPECT_EQ(r.schemas.at(1).name, "test.Payload");
    EXPECT_EQ(r.schemas.at(1).encoding, "protobuf");
    EXPECT_EQ(r.schemas.at(1).data, std::string("\x0a\x03x.y", 5));
  }
}

TEST(Mcap, SummaryIndexesPointAtChunksAndMessageIndexes) {
  const std::string path = temp_path("summary");
  WriterOptions o;
  o.chunk_size_bytes = 4 * 1024;
  write_file(path, 300, o);
  const std::string bytes = slurp(path);
  const Summary s = read_summary(path);
  EXPECT_EQ(s.schemas.size(), 1u);
  EXPECT_EQ(s.channels.size(), 3u);
  EXPECT_EQ(s.statistics.message_count, 900u);
  EXPECT_EQ(s.statistics.channel_count, 3u);
  EXPECT_EQ(s.statistics.schema_count, 1u);
  EXPECT_EQ(s.statistics.message_start_time_ns, kT0);
  EXPECT_EQ(s.statistics.message_end_time_ns, kT0 + 899 * 10'000'000ULL);
  for (const auto& [c, n] : s.statistics.channel_message_counts) EXPECT_EQ(n, 300u) << "channel " << c;
  ASSERT_EQ(s.chunk_indexes.size(), s.statistics.chunk_count);
  ASSERT_GT(s.chunk_indexes.size(), 5u);
  std::uint64_t previous_end = 0;
  for (const ChunkIndex& c : s.chunk_indexes) {
    EXPECT_EQ(bytes[c.chunk_start_offset], static_cast<char>(Opcode::chunk));
    EXPECT_EQ(le64(bytes, c.chunk_start_offset + 1) + 9, c.chunk_length);
    EXPECT_EQ(c.compression, "zstd");
    EXPECT_GE(c.message_start_time_ns, previous_end);
    EXPECT_LE(c.message_start_time_ns, c.message_end_time_ns);
    previous_end = c.message_end_time_ns;
    EXPECT_EQ(c.message_index_offsets.size(), 3u);
    std::uint64_t expected = c.chunk_start_offset + c.chunk_length;
    for (const auto& [channel, at] : c.message_index_offsets) {
      EXPECT_EQ(at, expected) << "channel " << channel;
      EXPECT_EQ(bytes[at], static_cast<char>(Opcode::message_index));
      expected = at + 9 + le64(bytes, at + 1);
    }
    EXPECT_EQ(c.message_index_length, expected - c.chunk_start_offset - c.chunk_length);
  }
  // The streaming reader found the same chunks with the same message indexes.
  ReadResult r;
  read_all(path, &r);
  ASSERT_EQ(r.chunks.size(), s.chunk_indexes.size());
  for (std::size_t i = 0; i < r.chunks.size(); ++i) {
    EXPECT_EQ(r.chunks[i].index.chunk_start_offset, s.chunk_indexes[i].chunk_start_offset);
    EXPECT_EQ(r.chunks[i].index.message_index_offsets, s.chunk_indexes[i].message_index_offsets);
  }
}

TEST(Mcap, DataAndSummaryCrcsCoverTheirBytes) {
  const std::string path = temp_path("crcs");
  write_file(path, 50);
  const std::string b = slurp(path);
  // Footer: op, len, summary_start, summary_offset_start, summary_crc, then the magic.
  const std::size_t footer = b.size() - 8 - 29;
  ASSERT_EQ(b[footer], static_cast<char>(Opcode::footer));
  const std::uint64_t summary_start = le64(b, footer + 9);
  // DataEnd (13 bytes) ends where the summary starts; its CRC covers every byte before it.
  const std::size_t data_end = summary_start - 13;
  ASSERT_EQ(b[data_end], static_cast<char>(Opcode::data_end));
  std::uint32_t stored = 0;
  std::memcpy(&stored, b.data() + data_end + 9, 4);
  EXPECT_EQ(stored, crc32(0, b.data(), data_end));
  std::memcpy(&stored, b.data() + footer + 25, 4);
  EXPECT_EQ(stored, crc32(0, b.data() + summary_start, footer + 25 - summary_start));
}

TEST(Mcap, CorruptedBytesAreRefusedByTheirCrc) {
  const std::string path = temp_path("crc_corrupt");
  WriterOptions o;
  o.compression = Compression::none;  // a flipped payload byte reaches the chunk CRC
  write_file(path, 50, o);
  const std::string good = slurp(path);
  const Summary s = read_summary(path);
  const ChunkIndex& c = s.chunk_indexes.front();

  std::string bad = good;
  bad[c.chunk_start_offset + c.chunk_length - 5] ^= 0x40;  // inside the last message of the chunk
  spit(path, bad);
  try {
    read_all(path);
    FAIL() << "a corrupt chunk was read";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("Chunk whose CRC does not match"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }

  bad = good;
  const std::size_t footer = bad.size() - 8 - 29;
  bad[le64(bad, footer + 9) + 20] ^= 0x01;  // inside the summary
  spit(path, bad);
  EXPECT_THROW(read_summary(path), McapError);
  try {
    read_all(path);
    FAIL() << "a corrupt summary was read";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("summary's CRC does not match"), std::string::npos) << e.what();
  }

  bad = good;
  bad[le64(bad, footer + 9) - 2] ^= 0x01;  // the DataEnd's CRC itself
  spit(path, bad);
  try {
    read_all(path);
    FAIL() << "a wrong data section CRC was accepted";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("data section's CRC does not match"), std::string::npos) << e.what();
  }
}

// Cut at every kind of place: inside the first chunk, between chunks, inside a later chunk,
// inside its message indexes, in the summary. Each complete chunk is read; recovery makes an
// indexed file of exactly them.
TEST(Mcap, CutFileYieldsEveryCompleteChunkAndRecovers) {
  const std::string full = temp_path("cut_full");
  WriterOptions o;
  o.chunk_size_bytes = 2 * 1024;
  write_file(full, 200, o);
  const std::string bytes = slurp(full);
  const Summary s = read_summary(full);
  ASSERT_GT(s.chunk_indexes.size(), 10u);
  const ChunkIndex& c5 = s.chunk_indexes[5];
  const std::uint64_t footer = bytes.size() - 8 - 29;
  const std::vector<std::uint64_t> cuts{
      s.chunk_indexes[0].chunk_start_offset + 40,                         // inside the first chunk
      c5.chunk_start_offset,                                              // between chunks
      c5.chunk_start_offset + c5.chunk_length / 2,                        // inside a chunk
      c5.chunk_start_offset + c5.chunk_length + 3,                        // inside its message indexes
      c5.chunk_start_offset + c5.chunk_length + c5.message_index_length,  // after them
      le64(bytes, footer + 9) + 30,                                       // inside the summary
  };
  for (const std::uint64_t cut : cuts) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    // Messages of the chunks that end before the cut.
    std::uint64_t expected = 0;
    std::size_t complete_chunks = 0;
    for (const ChunkIndex& c : s.chunk_indexes) {
      if (c.chunk_start_offset + c.chunk_length > cut) break;
      ++complete_chunks;
    }
    const std::string path = temp_path("cut");
    spit(path, bytes.substr(0, cut));
    ReadResult r;
    const std::vector<Message> got = read_all(path, &r);
    EXPECT_TRUE(r.truncated);
    EXPECT_FALSE(r.complete);
    EXPECT_FALSE(r.truncation.empty());
    EXPECT_EQ(r.chunks.size(), complete_chunks);
    for (const ChunkScan& c : r.chunks)
      for (const auto& [ch, entries] : c.messages) expected += entries.size();
    EXPECT_EQ(got.size(), expected);
    for (std::size_t k = 0; k < got.size(); ++k)
      EXPECT_EQ(got[k].data, payload(static_cast<int>(k % 3), static_cast<int>(k / 3)));
    EXPECT_THROW(read_summary(path), McapError);

    const McapWriter::Recovered rec = McapWriter::recover(path);
    EXPECT_FALSE(rec.had_summary);
    EXPECT_EQ(rec.chunks, complete_chunks);
    EXPECT_EQ(rec.messages, expected);
    ReadResult after;
    const std::vector<Message> again = read_all(path, &after);
    EXPECT_TRUE(after.complete);
    EXPECT_EQ(again.size(), expected);
    const Summary rs = read_summary(path);
    EXPECT_EQ(rs.statistics.message_count, expected);
    EXPECT_EQ(rs.chunk_indexes.size(), complete_chunks);
    EXPECT_EQ(McapWriter::recover(path).had_summary, true);  // a second recovery leaves it as it is
  }
}

// The real thing: a writing process killed by SIGKILL after it handed at least 3 chunks over.
TEST(Mcap, KilledWriterLeavesItsCompleteChunks) {
  const std::string path = temp_path("killed");
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    WriterOptions o;
    o.chunk_size_bytes = 1024;
    McapWriter w(path, o);
    const std::uint16_t ch = w.add_channel(w.add_schema("s", "protobuf", "x"), "t", "protobuf", {});
    std::uint64_t chunks = 0;
    for (std::uint64_t i = 0; i < 10'000'000; ++i) {  // bounded, should the parent not kill it
      const std::string p = "message " + std::to_string(i);
      w.write(ch, 0, i, i, p.data(), p.size());
      if (w.stats().chunks != chunks) {
        chunks = w.stats().chunks;
        if (::write(fds[1], "c", 1) != 1) ::_exit(1);
      }
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  char c;
  int chunks_seen = 0;
  while (chunks_seen < 3 && ::read(fds[0], &c, 1) == 1) ++chunks_seen;
  ::kill(child, SIGKILL);  // on every path: no writer outlives the test
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(fds[0]);
  ASSERT_EQ(chunks_seen, 3);
  ASSERT_TRUE(WIFSIGNALED(status));

  ReadResult r;
  const std::vector<Message> got = read_all(path, &r);
  EXPECT_FALSE(r.complete);
  EXPECT_GE(r.chunks.size(), 3u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].data, "message " + std::to_string(i));
  const McapWriter::Recovered rec = McapWriter::recover(path);
  EXPECT_EQ(rec.messages, got.size());
  EXPECT_EQ(read_summary(path).statistics.message_count, got.size());
}

TEST(Mcap, WriteErrorIsReportedWithTheSystemsReason) {
  try {
    McapWriter w("/dev/full");
    const std::uint16_t ch = w.add_channel(w.add_schema("s", "protobuf", "x"), "t", "protobuf", {});
    const std::string p(1000, 'x');
    for (int i = 0; i < 10000; ++i) w.write(ch, 0, static_cast<std::uint64_t>(i), 0, p.data(), p.size());
    w.close();
    FAIL() << "writing to /dev/full succeeded";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: write failed: No space left on device"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(McapWriter("/nonexistent-dir/x.mcap"), McapError);
}

TEST(Mcap, CorruptInputGivesAClearError) {
  const std::string path = temp_path("corrupt");
  spit(path, "this is not an MCAP file at all\n");
  try {
    read_mcap(path);
    FAIL();
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file (bad magic)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_summary(path), McapError);
  EXPECT_THROW(McapWriter::recover(path), McapError);
  EXPECT_THROW(read_mcap(temp_path("absent")), McapError);
  EXPECT_THROW(read_mcap("/tmp"), McapError);  // a directory

  spit(path, "");  // empty: nothing complete, reported as cut
  EXPECT_TRUE(read_mcap(path).truncated);
  EXPECT_THROW(McapWriter::recover(path), McapError);

  // A chunk of an unknown compression.
  WriterOptions o;
  o.compression = Compression::none;
  write_file(path, 5, o);
  std::string b = slurp(path);
  const std::size_t c = read_summary(path).chunk_indexes.front().chunk_start_offset;
  // compression string: after op(1) len(8) start(8) end(8) size(8) crc(4) -> u32 length 0.
  b.replace(c + 37, 4, std::string("\x03\x00\x00\x00", 4));  // claims 3 bytes of compression name
  spit(path, b);
  EXPECT_THROW(read_mcap(path), McapError);

  // Every single flipped byte of a small file: an McapError or a result, never a crash.
  write_file(path, 20);
  const std::string good = slurp(path);
  int errors = 0;
  for (std::size_t i = 0; i < good.size(); ++i) {
    {  // in place: the same size, no truncation (which would make the file system write it out)
      std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
      f.seekp(static_cast<std::streamoff>(i));
      f.put(static_cast<char>(good[i] ^ 0xFF));
      if (i > 0) {
        f.seekp(static_cast<std::streamoff>(i - 1));
        f.put(good[i - 1]);
      }
    }
    try {
      read_mcap(path);
      read_summary(path);
    } catch (const McapError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, static_cast<int>(good.size() / 2));
}

}  // namespace
}  // namespace coopnav::record
