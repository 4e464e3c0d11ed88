// Where tests find real data, and how they skip with a printed reason when it is
// absent (a user's clone has no ../shared; RTKLIB's data comes from scripts/setup).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

namespace coopnav::testing {

std::filesystem::path source_dir();

// ../shared/data beside the clone, or $COOPNAV_SHARED_DATA.
std::optional<std::filesystem::path> shared_data_dir();

// RTKLIB's test/data from Debian's source package (.cache/rtklib/test/data).
std::optional<std::filesystem::path> rtklib_test_data_dir();

// A file below a data dir, or nullopt when the dir or the file is missing.
std::optional<std::filesystem::path> data_file(const std::optional<std::filesystem::path>& dir,
                                               const std::string& relative);

// Writes `text` to `name` in the temporary directory and returns its path (inputs that a test
// makes up: malformed logs, configuration files).
inline std::filesystem::path write_temp_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace coopnav::testing

// Skips the current test, printing why, when a data file is absent.
#define COOPNAV_REQUIRE_DATA(optional_path, what)                                     \
  do {                                                                                \
    if (!(optional_path)) {                                                           \
      GTEST_SKIP() << "skipped: " << (what) << " not found (needs ../shared/data or " \
                   << "scripts/setup's .cache/rtklib)";                               \
    }                                                                                 \
  } while (0)
