#include "plain_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace coopnav::gnss {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The path as one single-quoted shell word.
std::string shell_word(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

PlainFile::PlainFile(const std::string& path) : plain_(path) {
  if (!ends_with(path, ".gz") && !ends_with(path, ".Z")) return;
  std::string pattern = (std::filesystem::temp_directory_path() / "coopnav-rinex-XXXXXX").string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) throw std::runtime_error("cannot create a temporary file to uncompress '" + path + "'");
  ::close(fd);
  plain_ = pattern;
  temporary_ = true;
  const std::string command = "gzip -dc -- " + shell_word(path) + " > " + shell_word(plain_) + " 2>/dev/null";
  if (std::system(command.c_str()) != 0) {
    std::remove(plain_.c_str());
    throw std::runtime_error("cannot uncompress '" + path + "' (gzip -dc failed)");
  }
}

PlainFile::~PlainFile() {
  if (temporary_) std::remove(plain_.c_str());
}

}  // namespace coopnav::gnss
