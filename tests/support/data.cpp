#include "coopnav/testing/data.hpp"

#include <cstdlib>

namespace coopnav::testing {

std::filesystem::path source_dir() { return COOPNAV_SOURCE_DIR; }

std::optional<std::filesystem::path> shared_data_dir() {
  if (const char* env = std::getenv("COOPNAV_SHARED_DATA"); env && *env) {
    if (std::filesystem::is_directory(env)) return std::filesystem::path(env);
  }
  const auto dir = source_dir().parent_path() / "shared" / "data";
  if (std::filesystem::is_directory(dir)) return dir;
  return std::nullopt;
}

std::optional<std::filesystem::path> rtklib_test_data_dir() {
  const auto dir = source_dir() / ".cache" / "rtklib" / "test" / "data";
  if (std::filesystem::is_directory(dir)) return dir;
  return std::nullopt;
}

std::optional<std::filesystem::path> data_file(const std::optional<std::filesystem::path>& dir,
                                               const std::string& relative) {
  if (!dir) return std::nullopt;
  auto p = *dir / relative;
  if (!std::filesystem::exists(p)) return std::nullopt;
  return p;
}

}  // namespace coopnav::testing
