// The swarm manifest (GIVEN/WHEN/THEN): every manifest the repository ships loads and names
// vehicles of its scenario; fields read as written, with their defaults; every invalid manifest
// is refused with an error naming the file and the field.
#include "coopnav/services/launch/manifest.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "coopnav/sim/scenario.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::launch {
namespace {

namespace fs = std::filesystem;

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const fs::path kScenario = testing::source_dir() / "sim/scenarios/paper/mu0_dchi70_r100.yaml";

// Every manifest of deploy/ (any folder) and of the launcher's test manifests but the bad_ ones.
std::vector<fs::path> shipped_manifests() {
  std::vector<fs::path> out;
  for (const fs::path& dir :
       {testing::source_dir() / "deploy", testing::source_dir() / "services/cli/tests/manifests"})
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (e.path().extension() != ".yaml" || e.path().filename().string().rfind("bad_", 0) == 0) continue;
      const std::string text = (std::ostringstream() << std::ifstream(e.path()).rdbuf()).str();
      if (text.find("\nvehicles:") != std::string::npos)
        out.push_back(e.path());  // not a camera or vehicle file
    }
  std::sort(out.begin(), out.end());
  return out;
}

const ServiceSpec& service(const Manifest& m, const std::string& vehicle, const std::string& name) {
  for (const auto& s : m.services)
    if (s.vehicle == vehicle && s.service == name) return s;
  throw std::runtime_error("no " + vehicle + "/" + name);
}

TEST(Manifest, EveryShippedManifestLoadsAndNamesTheVehiclesOfItsScenario) {
  // GIVEN every swarm manifest in the repository
  const auto manifests = shipped_manifests();
  ASSERT_GE(manifests.size(), 3u);
  EXPECT_EQ(std::count_if(manifests.begin(), manifests.end(),
                          [](const fs::path& p) { return p.parent_path().filename() == "swarm"; }),
            2);
  for (const fs::path& path : manifests) {
    SCOPED_TRACE(path.string());
    // WHEN it is loaded, and its scenario too
    const Manifest m = load_manifest(path);
    const sim::Scenario sc = sim::load_scenario(m.scenario);
    // THEN every vehicle it runs is a vehicle of the scenario, in the scenario's role
    ASSERT_FALSE(m.services.empty());
    for (const auto& s : m.services) {
      const auto v = std::find_if(sc.vehicles.begin(), sc.vehicles.end(),
                                  [&](const auto& x) { return x.id == s.vehicle; });
      ASSERT_NE(v, sc.vehicles.end()) << s.vehicle;
      EXPECT_EQ(s.chief, v->role == sim::Role::chief) << s.vehicle;
    }
    EXPECT_GT(run_duration_s(m, sc.duration_s), 0.0);
  }
}

TEST(Manifest, ThePaperManifestReadsAsWritten) {
  // GIVEN the demo's manifest
  // WHEN it is loaded
  const Manifest m = load_manifest(testing::source_dir() / "deploy/swarm/paper_mu0_dchi70_r100.yaml");
  // THEN its fields, its chief's four services with the evaluator and its Fast DDS deputies
  EXPECT_EQ(m.name, "paper-mu0-dchi70-r100");
  EXPECT_EQ(fs::canonical(m.scenario), fs::canonical(kScenario));
  EXPECT_EQ(m.domain, 42);
  EXPECT_EQ(m.rate, 10.0);
  EXPECT_EQ(m.restart, RestartPolicy::on_failure);
  EXPECT_EQ(m.max_restarts, 3);
  EXPECT_TRUE(m.monitor);
  ASSERT_EQ(m.services.size(), 6u);
  for (const char* s : {"sensors", "gnss", "vision", "estimator"})
    EXPECT_TRUE(service(m, "chief", s).chief) << s;
  EXPECT_EQ(service(m, "chief", "estimator").extra_args, std::vector<std::string>{"--evaluate"});
  EXPECT_TRUE(service(m, "chief", "gnss").extra_args.empty());
  EXPECT_EQ(service(m, "deputy2", "gnss").dds, "fastdds");
  EXPECT_EQ(service(m, "deputy2", "gnss").stop_s, -1.0);
}

TEST(Manifest, TheJoinLeaveManifestSchedulesItsSecondDeputy) {
  // GIVEN deploy/swarm/join_leave.yaml, whose vehicles name no services
  // WHEN it is loaded
  const Manifest m = load_manifest(testing::source_dir() / "deploy/swarm/join_leave.yaml");
  // THEN the chief runs the four services, the deputies gnss, and deputy2 flies from 20 s to 40 s
  EXPECT_EQ(m.services.size(), 6u);
  EXPECT_EQ(m.rate, 4.0);
  EXPECT_EQ(m.duration_s, 60.0);
  EXPECT_EQ(service(m, "deputy2", "gnss").start_s, 20.0);
  EXPECT_EQ(service(m, "deputy2", "gnss").stop_s, 40.0);
  EXPECT_EQ(service(m, "deputy1", "gnss").start_s, 0.0);
  EXPECT_EQ(run_duration_s(m, 300.0), 60.0);
  EXPECT_EQ(run_duration_s(m, 50.0), 50.0);
}

TEST(Manifest, SourcesAndArgumentsReachTheirServicesWithPathsFromTheManifestFolder) {
  // GIVEN the sources test manifest: a RINEX pair that does not exist, an image folder that does
  const fs::path path = testing::source_dir() / "services/cli/tests/manifests/sources.yaml";
  // WHEN it is loaded
  const Manifest m = load_manifest(path);
  // THEN sources come first, then args; an existing relative path is taken from the manifest's folder
  EXPECT_EQ(
      service(m, "chief", "gnss").extra_args,
      (std::vector<std::string>{"--source", "rinex:absent_chief.obs,absent.nav", "--replay-speed", "0"}));
  EXPECT_EQ(service(m, "chief", "vision").extra_args,
            (std::vector<std::string>{"--frames", "images:" + (path.parent_path() / ".").string()}));
  EXPECT_EQ(service(m, "deputy1", "gnss").extra_args,
            (std::vector<std::string>{"--source", "tcp:127.0.0.1:5000", "--format", "ubx"}));
  EXPECT_EQ(resolve_source_paths("serial:/dev/ttyACM0@115200", path.parent_path()),
            "serial:/dev/ttyACM0@115200");
}

TEST(Manifest, LeftOutFieldsTakeTheirDefaults) {
  // GIVEN a manifest with a scenario and two vehicles given by id and role only
  const fs::path path = fs::temp_directory_path() / "launch-defaults.yaml";
  const std::string yaml =
      "scenario: " + kScenario.string() + "\nvehicles:\n  - {id: chief, role: chief}\n  - {id: deputy1}\n";
  // WHEN it is parsed
  const Manifest m = parse_manifest(yaml, path);
  // THEN the name is the file's stem and every other field its default
  EXPECT_EQ(m.name, "launch-defaults");
  EXPECT_EQ(m.domain, 0);
  EXPECT_EQ(m.rate, 1.0);
  EXPECT_EQ(m.duration_s, 0.0);
  EXPECT_EQ(m.restart, RestartPolicy::on_failure);
  EXPECT_EQ(to_string(m.restart), "on-failure");
  EXPECT_EQ(m.max_restarts, 3);
  EXPECT_EQ(m.restart_delay_s, 1.0);
  EXPECT_TRUE(m.monitor);
  ASSERT_EQ(m.services.size(), 5u);
  EXPECT_EQ(service(m, "deputy1", "gnss").dds, "cyclone");
  EXPECT_FALSE(service(m, "deputy1", "gnss").chief);
  EXPECT_EQ(default_services(true), (std::vector<std::string>{"sensors", "gnss", "vision", "estimator"}));
}

struct Invalid {
  const char* what;
  std::string yaml;  // after the scenario line, unless it starts with '!'
  std::string field, message;
};

TEST(Manifest, InvalidManifestsAreRefusedNamingTheFileAndTheField) {
  // GIVEN manifests each wrong in one field
  const std::string scenario = "scenario: " + kScenario.string() + "\n";
  const std::string vehicles = "vehicles:\n  - {id: chief, role: chief}\n  - {id: deputy1}\n";
  const std::vector<Invalid> cases = {
      {"not YAML", "!vehicles: [chief\n", "", "not valid YAML"},
      {"a list", "!- a\n- b\n", "", "expected a map of manifest fields"},
      {"no scenario", "!" + vehicles, "scenario", "missing"},
      {"absent scenario", "!scenario: nowhere.yaml\n" + vehicles, "scenario", "nowhere.yaml does not exist"},
      {"misspelt field", "max_restart: 2\n" + vehicles, "max_restart", "unknown field (line 2)"},
      {"unsafe name", "name: ../../etc/x\n" + vehicles, "name", "'../../etc/x': expected at most 64 letters"},
      {"domain not a number", "domain: abc\n" + vehicles, "domain",
       "expected an integer, 0 to 232, got 'abc'"},
      {"domain too large", "domain: 300\n" + vehicles, "domain", "expected 0 to 232, got 300"},
      {"zero rate", "clock_rate: 0\n" + vehicles, "clock_rate", "expected 0.01 to 1000, got 0"},
      {"negative duration", "duration_s: -1\n" + vehicles, "duration_s", "expected 0 to 1e+07 s"},
      {"unknown policy", "restart: sometimes\n" + vehicles, "restart",
       "expected never, on-failure or always, got 'sometimes'"},
      {"negative restarts", "max_restarts: -1\n" + vehicles, "max_restarts", "expected 0 to 1000"},
      {"long delay", "restart_delay_s: 900\n" + vehicles, "restart_delay_s", "expected 0 to 600 s, got 900"},
      {"monitor not a bool", "monitor: maybe\n" + vehicles, "monitor", "expected true or false, got 'maybe'"},
      {"no vehicles", "domain: 1\n", "vehicles", "expected a list of vehicles"},
      {"empty vehicles", "vehicles: []\n", "vehicles", "expected a list of vehicles"},
      {"vehicle without id", "vehicles:\n  - {role: chief}\n", "vehicles/#1/id", "missing"},
      {"vehicle not a map", "vehicles:\n  - chief\n", "vehicles/#1", "expected a map"},
      {"unknown role", "vehicles:\n  - {id: chief, role: pilot}\n", "vehicles/chief/role",
       "expected chief or deputy, got 'pilot'"},
      {"unknown vendor", "vehicles:\n  - {id: deputy1, dds: opendds}\n", "vehicles/deputy1/dds",
       "expected cyclone or fastdds, got 'opendds'"},
      {"unknown service", "vehicles:\n  - {id: chief, role: chief, services: [gnss, radar]}\n",
       "vehicles/chief/services", "got 'radar'"},
      {"service twice", "vehicles:\n  - {id: deputy1, services: [gnss, gnss]}\n", "vehicles/deputy1/services",
       "'gnss' twice"},
      {"two vehicles one id", "vehicles:\n  - {id: deputy1}\n  - {id: deputy1}\n", "vehicles/deputy1/id",
       "a second vehicle with this id"},
      {"two chiefs", "vehicles:\n  - {id: c1, role: chief}\n  - {id: c2, role: chief}\n", "vehicles/c2/role",
       "a second chief (c1 is the chief)"},
      {"negative start", "vehicles:\n  - {id: deputy2, start_s: -5}\n", "vehicles/deputy2/start_s",
       "expected 0 to 1e+07 s, got -5"},
      {"stop before start", "vehicles:\n  - {id: deputy2, start_s: 40, stop_s: 20}\n",
       "vehicles/deputy2/stop_s", "expected after start_s"},
      {"misspelt vehicle field", "vehicles:\n  - {id: deputy1, start: 3}\n", "vehicles/deputy1/start",
       "unknown field"},
      {"source for estimator", "vehicles:\n  - {id: chief, role: chief, sources: {estimator: 'ubx:x'}}\n",
       "vehicles/chief/sources", "'estimator' takes no source"},
      {"args not a list", "vehicles:\n  - {id: chief, role: chief, args: {gnss: --cdgnss}}\n",
       "vehicles/chief/args/gnss", "expected a list of arguments"},
      {"args for a service not run", "vehicles:\n  - {id: deputy1, args: {vision: [--x]}}\n",
       "vehicles/deputy1/services", "sources/args for 'vision', which the vehicle does not run"},
  };
  const fs::path path = fs::temp_directory_path() / "launch-invalid.yaml";
  for (const Invalid& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string yaml = c.yaml.front() == '!' ? c.yaml.substr(1) : scenario + c.yaml;
    // WHEN it is parsed
    try {
      parse_manifest(yaml, path);
      ADD_FAILURE() << "accepted";
    } catch (const ManifestError& e) {
      // THEN the error names the file and the field, and says what is wrong
      EXPECT_EQ(e.file(), path.string());
      EXPECT_EQ(e.field(), c.field);
      EXPECT_PRED2(starts_with, e.what(), path.string() + ": " + (c.field.empty() ? "" : c.field + ": "));
      EXPECT_PRED2(contains, e.what(), c.message);
    }
  }
}

TEST(Manifest, AMissingFileAndTheShippedBadManifestAreNamed) {
  // GIVEN a path with no file, and the bad-sources test manifest
  const fs::path bad = testing::source_dir() / "services/cli/tests/manifests/bad_sources.yaml";
  // WHEN they are loaded
  // THEN each error names its file (and the field of the bad one)
  try {
    load_manifest("/nonexistent/swarm.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ManifestError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/swarm.yaml: cannot be read");
  }
  try {
    load_manifest(bad);
    ADD_FAILURE() << "accepted";
  } catch (const ManifestError& e) {
    EXPECT_EQ(e.field(), "vehicles/chief/sources");
    EXPECT_PRED2(starts_with, e.what(),
                 bad.string() + ": vehicles/chief/sources: 'estimator' takes no source");
  }
}

}  // namespace
}  // namespace coopnav::launch
