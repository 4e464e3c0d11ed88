#include "coopnav/sim/data_dir.hpp"

#include <cstdlib>
#include <system_error>

namespace coopnav::sim {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("COOPNAV_DATA_DIR"); env != nullptr && *env != '\0') return env;
  // The program's real path (symlinks resolved), so a link in another bin/ still finds its tree.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  // COOPNAV_DATA_FROM_BIN is relative (GNUInstallDirs' bin -> share/coopnav), never an absolute path.
  return (exe.parent_path() / COOPNAV_DATA_FROM_BIN).lexically_normal();
}

std::string resolve_nav_file(const std::string& name, const std::filesystem::path& data_dir) {
  const std::string prefix = "rtklib:";
  if (name.rfind(prefix, 0) != 0) return name;
  return (data_dir / "data" / "rtklib" / name.substr(prefix.size())).string();
}

std::string resolve_nav_file(const std::string& name) {
  if (name.rfind("rtklib:", 0) != 0) return name;
  return resolve_nav_file(name, data_dir());
}

}  // namespace coopnav::sim
