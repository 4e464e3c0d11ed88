#include "coopnav/sim/data_dir.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace coopnav::sim {
namespace {

// COOPNAV_DATA_DIR set (or unset, for nullptr) for one scope, restored after it.
class ScopedDataDirEnv {
 public:
  explicit ScopedDataDirEnv(const char* value) {
    if (const char* old = std::getenv(kName)) old_ = old;
    if (value != nullptr) {
      setenv(kName, value, 1);
    } else {
      unsetenv(kName);
    }
  }
  ~ScopedDataDirEnv() {
    if (old_) {
      setenv(kName, old_->c_str(), 1);
    } else {
      unsetenv(kName);
    }
  }
  ScopedDataDirEnv(const ScopedDataDirEnv&) = delete;
  ScopedDataDirEnv& operator=(const ScopedDataDirEnv&) = delete;

 private:
  static constexpr const char* kName = "COOPNAV_DATA_DIR";
  std::optional<std::string> old_;
};

TEST(DataDir, BesideTheProgramWithoutTheVariable) {
  const ScopedDataDirEnv env(nullptr);
  const std::filesystem::path dir = data_dir();
  // This test runs from build/tests/: build/share/coopnav links to the source tree's data.
  EXPECT_EQ(dir.filename(), "coopnav");
  EXPECT_EQ(dir.parent_path().filename(), "share");
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "sim/scenarios/paper/mu0_dchi70_r100.yaml")) << dir;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "deploy/dds/loopback/cyclonedds.xml")) << dir;
}

TEST(DataDir, TheVariableWinsUnlessEmpty) {
  {
    const ScopedDataDirEnv env("/opt/elsewhere/coopnav");
    EXPECT_EQ(data_dir(), "/opt/elsewhere/coopnav");
  }
  std::filesystem::path beside;
  {
    const ScopedDataDirEnv env(nullptr);
    beside = data_dir();
  }
  const ScopedDataDirEnv env("");
  EXPECT_EQ(data_dir(), beside);
}

TEST(DataDir, RtklibNamesResolveBelowTheDataDir) {
  EXPECT_EQ(resolve_nav_file("rtklib:brdc1820.10n", "/d"), "/d/data/rtklib/brdc1820.10n");
  EXPECT_EQ(resolve_nav_file("nav/brdc1820.10n", "/d"), "nav/brdc1820.10n");  // a path stays as given
  const ScopedDataDirEnv env("/d");
  EXPECT_EQ(resolve_nav_file("rtklib:brdc1830.10n"), "/d/data/rtklib/brdc1830.10n");
  EXPECT_EQ(resolve_nav_file("/abs/brdc1830.10n"), "/abs/brdc1830.10n");
}

}  // namespace
}  // namespace coopnav::sim
