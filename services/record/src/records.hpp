// Encoding and decoding of MCAP record fields (little-endian integers, uint32-prefixed
// strings and maps), shared by the writer and the reader. Private to the library.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>

#include "coopnav/services/record/mcap.hpp"

namespace coopnav::record::detail {

// Appends fields to a byte string.
class Out {
 public:
  explicit Out(std::string& s) : s_(s) {}
  Out& u8(std::uint8_t v) {
    s_.push_back(static_cast<char>(v));
    return *this;
  }
  Out& u16(std::uint16_t v) { return le(v, 2); }
  Out& u32(std::uint32_t v) { return le(v, 4); }
  Out& u64(std::uint64_t v) { return le(v, 8); }
  Out& str(std::string_view v) {
    u32(static_cast<std::uint32_t>(v.size()));
    s_.append(v);
    return *this;
  }
  Out& raw(std::string_view v) {
    s_.append(v);
    return *this;
  }
  Out& string_map(const std::map<std::string, std::string>& m) {
    std::uint64_t n = 0;
    for (const auto& [k, v] : m) n += 8 + k.size() + v.size();
    u32(static_cast<std::uint32_t>(n));
    for (const auto& [k, v] : m) str(k).str(v);
    return *this;
  }
  Out& u16_u64_map(const std::map<std::uint16_t, std::uint64_t>& m) {
    u32(static_cast<std::uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) u16(k).u64(v);
    return *this;
  }

 private:
  Out& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) s_.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
    return *this;
  }
  std::string& s_;
};

// One record: opcode, uint64 content length, content.
inline void append_record(std::string& out, Opcode op, const std::string& content) {
  Out(out).u8(static_cast<std::uint8_t>(op)).u64(content.size()).raw(content);
}

// Reads fields of one record's content; every overrun throws McapError naming the record and
// the file offset where it starts.
class In {
 public:
  In(std::string_view content, const char* record, std::uint64_t offset)
      : p_(content), record_(record), offset_(offset) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(take(1)[0]); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() { return std::string(take(u32())); }
  std::string_view rest() {
    std::string_view r = p_;
    p_ = {};
    return r;
  }
  std::map<std::string, std::string> string_map() {
    In m(take(u32()), record_, offset_);
    std::map<std::string, std::string> out;
    while (!m.p_.empty()) {
      std::string k = m.str();
      out[k] = m.str();
    }
    return out;
  }
  std::map<std::uint16_t, std::uint64_t> u16_u64_map() {
    In m(take(u32()), record_, offset_);
    std::map<std::uint16_t, std::uint64_t> out;
    while (!m.p_.empty()) {
      const std::uint16_t k = m.u16();
      out[k] = m.u64();
    }
    return out;
  }
  std::string_view take(std::uint64_t n) {
    if (n > p_.size()) {
      throw McapError(std::string(record_) + " record at byte " + std::to_string(offset_) +
                      ": a field runs past the end of the record");
    }
    std::string_view v = p_.substr(0, n);
    p_.remove_prefix(n);
    return v;
  }

 private:
  std::uint64_t le(int n) {
    const std::string_view b = take(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(b[static_cast<std::size_t>(i)]);
    return v;
  }
  std::string_view p_;
  const char* record_;
  std::uint64_t offset_;
};

std::string encode(const Schema& s);
std::string encode(const Channel& c);
std::string encode(const ChunkIndex& c);
std::string encode(const Statistics& s);
Schema decode_schema(std::string_view content, std::uint64_t offset);
Channel decode_channel(std::string_view content, std::uint64_t offset);
ChunkIndex decode_chunk_index(std::string_view content, std::uint64_t offset);
Statistics decode_statistics(std::string_view content, std::uint64_t offset);

}  // namespace coopnav::record::detail
