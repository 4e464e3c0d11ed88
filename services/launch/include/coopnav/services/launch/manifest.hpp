// The swarm manifest (deploy/swarm/*.yaml): which services of which vehicles a launcher runs,
// on which DDS vendor, from which simulated time to which, and how crashed services restart.
//
// load_manifest() checks every field before anything starts. A corrupt or invalid manifest
// throws ManifestError, whose message names the file and the field ("FILE: vehicles/deputy1/dds:
// expected cyclone or fastdds, got 'opendds'"), an unknown field included (a misspelt
// `max_restart` would otherwise be ignored in silence).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace coopnav::launch {

enum class RestartPolicy { never, on_failure, always };
std::string_view to_string(RestartPolicy p);  // "never", "on-failure", "always" (the manifest's words)

// One process of a vehicle: `coopnav SERVICE --vehicle VEHICLE ...`.
struct ServiceSpec {
  std::string vehicle, service, dds;
  bool chief = false;
  double start_s = 0.0;                 // simulated seconds from the scenario's start
  double stop_s = -1.0;                 // simulated seconds; < 0: runs to the end
  std::vector<std::string> extra_args;  // from the vehicle's sources: and args:
  std::string label() const { return vehicle + "/" + service; }
};

struct Manifest {
  std::filesystem::path path;  // the file it was read from
  std::string name;            // default: the file's stem
  std::string scenario;        // resolved: relative to the manifest when it exists there
  int domain = 0;
  double rate = 1.0;        // clock_rate: simulated seconds per wall second
  double duration_s = 0.0;  // 0: the scenario's duration
  RestartPolicy restart = RestartPolicy::on_failure;
  int max_restarts = 3;
  double restart_delay_s = 1.0;  // wall seconds before a crashed service is started again
  bool monitor = true;           // the ground station's monitor as one more process
  std::vector<ServiceSpec> services;
};

// What is wrong with a manifest: the file, the field ("" for the file as a whole, "vehicles/chief/
// role" for a vehicle's), and the whole message "FILE: FIELD: WHAT" as what().
class ManifestError : public std::runtime_error {
 public:
  ManifestError(std::string file, std::string field, const std::string& what);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_, field_;
};

// The services a vehicle runs when its manifest entry names none.
std::vector<std::string> default_services(bool chief);

// Reads and checks a manifest file. Throws ManifestError.
Manifest load_manifest(const std::filesystem::path& path);
// The same from YAML text; `path` names it in errors, gives the default name and the folder that
// relative scenario and source paths are taken from.
Manifest parse_manifest(std::string_view yaml, const std::filesystem::path& path);

// A source spec whose argument is a path (ubx:FILE, rtcm3:FILE, rinex:OBS,NAV, images:DIR,
// video:FILE) with each relative path taken from the manifest's folder when it exists there, as
// for scenario:. Other specs (serial:, tcp:, camera:) come back unchanged.
std::string resolve_source_paths(const std::string& spec, const std::filesystem::path& manifest_dir);

// The simulated length of a run: the manifest's duration_s, at most the scenario's.
double run_duration_s(const Manifest& m, double scenario_duration_s);

}  // namespace coopnav::launch
