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
  std::string inner;  // the name without the compression suffix
  for (const char* z : {".gz", ".GZ", ".Z", ".z"})
    if (inner.empty() && ends_with(path, z)) inner = path.substr(0, path.size() - std::string(z).size());
  if (inner.empty()) return;
  // The copy keeps the inner extension: RTKLIB runs crx2rnx on a Hatanaka file by its name
  // (.crx, .yyd), as IGS daily files are.
  const std::string name = std::filesystem::path(inner).filename().string();
  const auto dot = name.rfind('.');
  const std::string extension = dot == std::string::npos ? "" : name.substr(dot);
  std::string pattern =
      (std::filesystem::temp_directory_path() / "coopnav-rinex-XXXXXX").string() + extension;
  const int fd = ::mkstemps(pattern.data(), static_cast<int>(extension.size()));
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
