// Private: a RINEX file as RTKLIB may read it. RTKLIB reads a compressed file (.gz, .Z) by
// uncompressing it beside the original and deleting that copy afterwards, so two readers of one
// file at once (parallel tests, two services) take it from each other, and a read-only data
// folder cannot be read at all. PlainFile uncompresses into a private temporary file instead.
#pragma once

#include <string>

namespace coopnav::gnss {

class PlainFile {
 public:
  // Throws std::runtime_error naming the file when it cannot be uncompressed.
  explicit PlainFile(const std::string& path);
  ~PlainFile();
  PlainFile(const PlainFile&) = delete;
  PlainFile& operator=(const PlainFile&) = delete;
  const std::string& path() const { return plain_; }

 private:
  std::string plain_;
  bool temporary_ = false;
};

}  // namespace coopnav::gnss
