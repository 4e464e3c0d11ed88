#include "fuzz_support.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <system_error>

namespace coopnav::fuzz {
namespace {

struct Scratch {
  std::filesystem::path dir;
  Scratch() {
    dir = std::filesystem::temp_directory_path() / ("coopnav-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
};

}  // namespace

const std::filesystem::path& scratch_dir() {
  static const Scratch scratch;
  return scratch.dir;
}

std::string write_scratch(const std::string& name, std::span<const std::uint8_t> bytes) {
  const std::filesystem::path p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

std::optional<Record> RecordReader::next() {
  if (data_.empty()) return std::nullopt;
  Record r;
  r.tag = data_[0];
  std::size_t length = 0;
  if (data_.size() >= 3)
    length = static_cast<std::size_t>(data_[1]) | static_cast<std::size_t>(data_[2]) << 8;
  const std::size_t start = std::min<std::size_t>(3, data_.size());
  const std::size_t n = std::min(length, data_.size() - start);
  r.bytes = data_.subspan(start, n);
  data_ = data_.subspan(start + n);
  return r;
}

void append_record(std::string& out, std::uint8_t tag, std::string_view bytes) {
  const std::size_t n = std::min<std::size_t>(bytes.size(), 0xFFFF);
  out.push_back(static_cast<char>(tag));
  out.push_back(static_cast<char>(n & 0xFF));
  out.push_back(static_cast<char>(n >> 8));
  out.append(bytes.substr(0, n));
}

}  // namespace coopnav::fuzz
