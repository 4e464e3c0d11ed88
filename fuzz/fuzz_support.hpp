// What the harnesses share: a scratch file for readers that take a path, and the record framing
// of the message harnesses. Built into the libFuzzer binaries (COOPNAV_FUZZ=ON) and into the
// replay programs of every build, so a crash input kept under fuzz/regressions/ runs in ctest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace coopnav::fuzz {

// A private folder under the temporary directory (one per process), removed at exit.
const std::filesystem::path& scratch_dir();

// Writes `bytes` to scratch_dir()/name and returns its path.
std::string write_scratch(const std::string& name, std::span<const std::uint8_t> bytes);

// The message harnesses read their input as records: [tag u8][length u16 little-endian][length
// bytes]. A record cut short by the end of the input is delivered with what is there.
struct Record {
  std::uint8_t tag = 0;
  std::span<const std::uint8_t> bytes;
};

class RecordReader {
 public:
  explicit RecordReader(std::span<const std::uint8_t> data) : data_(data) {}
  std::optional<Record> next();

 private:
  std::span<const std::uint8_t> data_;
};

// Appends one record to `out` (the seed generator's side of the framing).
void append_record(std::string& out, std::uint8_t tag, std::string_view bytes);

}  // namespace coopnav::fuzz
