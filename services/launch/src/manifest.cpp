#include "coopnav/services/launch/manifest.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace coopnav::launch {
namespace {

const std::vector<std::string> kKnownServices = {"sensors", "gnss", "vision", "estimator"};
const std::set<std::string> kTopFields = {"name",       "scenario",    "domain",          "clock_rate",
                                          "duration_s", "restart",     "restart_delay_s", "monitor",
                                          "vehicles",   "max_restarts"};
const std::set<std::string> kVehicleFields = {"id",      "role",   "dds",     "services",
                                              "start_s", "stop_s", "sources", "args"};

bool known_service(const std::string& s) {
  return std::find(kKnownServices.begin(), kKnownServices.end(), s) != kKnownServices.end();
}

// A manifest or vehicle name: it names the control FIFO's file and the processes' labels.
bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || s.front() == '.') return false;
  return std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) != 0 || c == '-' || c == '_' || c == '.';
  });
}

std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string at_line(const YAML::Node& n) {
  const YAML::Mark mark = n.Mark();
  return mark.line >= 0 ? " (line " + std::to_string(mark.line + 1) + ")" : std::string();
}

// Field access that turns every wrong type or value into a ManifestError naming the field.
class Reader {
 public:
  explicit Reader(const std::filesystem::path& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw ManifestError(path_.string(), field, what);
  }

  template <class T>
  T get(const YAML::Node& n, const std::string& field, const std::string& expected) const {
    if (n.IsScalar()) {
      try {
        return n.as<T>();
      } catch (const YAML::Exception&) {
        fail(field, "expected " + expected + ", got '" + n.Scalar() + "'" + at_line(n));
      }
    }
    fail(field, "expected " + expected + at_line(n));
  }

  double number(const YAML::Node& n, const std::string& field, double lo, double hi,
                const std::string& unit) const {
    const std::string range = shortest(lo) + " to " + shortest(hi) + unit;
    const double v = get<double>(n, field, "a number, " + range);
    if (!(v >= lo && v <= hi)) fail(field, "expected " + range + ", got " + n.Scalar() + at_line(n));
    return v;
  }

  int integer(const YAML::Node& n, const std::string& field, int lo, int hi) const {
    const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
    const int v = get<int>(n, field, "an integer, " + range);
    if (v < lo || v > hi) fail(field, "expected " + range + ", got " + n.Scalar() + at_line(n));
    return v;
  }

  std::string one_of(const YAML::Node& n, const std::string& field,
                     const std::vector<std::string>& words) const {
    std::string list;
    for (std::size_t i = 0; i < words.size(); ++i)
      list += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
    const auto v = get<std::string>(n, field, list);
    if (std::find(words.begin(), words.end(), v) == words.end())
      fail(field, "expected " + list + ", got '" + v + "'" + at_line(n));
    return v;
  }

  std::string name(const YAML::Node& n, const std::string& field) const {
    const auto v = get<std::string>(n, field, "a name");
    if (!valid_name(v))
      fail(field, "'" + v + "': expected at most 64 letters, digits, '-', '_' or '.', not starting with '.'");
    return v;
  }

  void known_fields(const YAML::Node& map, const std::string& prefix,
                    const std::set<std::string>& known) const {
    for (const auto& kv : map) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      if (known.count(key) == 0) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        fail(prefix + key, "unknown field" + at_line(kv.first) + " (known: " + list + ")");
      }
    }
  }

 private:
  const std::filesystem::path& path_;
};

void read_vehicle(const Reader& r, const YAML::Node& v, std::size_t index, const std::filesystem::path& dir,
                  Manifest& m) {
  const std::string where = "vehicles/#" + std::to_string(index + 1);
  if (!v.IsMap()) r.fail(where, "expected a map with id, role, dds, services" + at_line(v));
  if (!v["id"]) r.fail(where + "/id", "missing: every vehicle needs an id");
  const std::string id = r.name(v["id"], where + "/id");
  const std::string at = "vehicles/" + id + "/";
  r.known_fields(v, at, kVehicleFields);
  for (const auto& s : m.services)
    if (s.vehicle == id) r.fail(at + "id", "a second vehicle with this id");
  const std::string role = v["role"] ? r.one_of(v["role"], at + "role", {"chief", "deputy"}) : "deputy";
  const bool chief = role == "chief";
  if (chief)
    for (const auto& s : m.services)
      if (s.chief) r.fail(at + "role", "a second chief (" + s.vehicle + " is the chief)");
  const std::string dds = v["dds"] ? r.one_of(v["dds"], at + "dds", {"cyclone", "fastdds"}) : "cyclone";
  std::vector<std::string> services;
  if (const YAML::Node list = v["services"]) {
    if (!list.IsSequence() || list.size() == 0)
      r.fail(at + "services",
             "expected a list of services (sensors, gnss, vision, estimator)" + at_line(list));
    for (const auto& s : list) {
      const std::string service = r.one_of(s, at + "services", kKnownServices);
      if (std::find(services.begin(), services.end(), service) != services.end())
        r.fail(at + "services", "'" + service + "' twice");
      services.push_back(service);
    }
  } else {
    services = default_services(chief);
  }
  const double start_s = v["start_s"] ? r.number(v["start_s"], at + "start_s", 0.0, 1e7, " s") : 0.0;
  double stop_s = -1.0;
  if (v["stop_s"]) {
    stop_s = r.number(v["stop_s"], at + "stop_s", 0.0, 1e7, " s");
    if (stop_s <= start_s) r.fail(at + "stop_s", "expected after start_s (" + v["stop_s"].Scalar() + " s)");
  }
  // sources: {gnss: SPEC, vision: SPEC} -> gnss --source SPEC, vision --frames SPEC;
  // args: {SERVICE: [ARG...]} -> appended to that service's command line.
  std::map<std::string, std::vector<std::string>> extra;
  if (const YAML::Node src = v["sources"]) {
    if (!src.IsMap()) r.fail(at + "sources", "expected a map, e.g. {gnss: 'ubx:log.ubx'}" + at_line(src));
    for (const auto& kv : src) {
      const std::string service = r.get<std::string>(kv.first, at + "sources", "a service name");
      if (service != "gnss" && service != "vision")
        r.fail(at + "sources", "'" + service + "' takes no source (gnss: --source, vision: --frames)");
      const std::string spec = resolve_source_paths(
          r.get<std::string>(kv.second, at + "sources/" + service, "a source spec"), dir);
      extra[service].insert(extra[service].end(), {service == "gnss" ? "--source" : "--frames", spec});
    }
  }
  if (const YAML::Node args = v["args"]) {
    if (!args.IsMap()) r.fail(at + "args", "expected a map of service to argument list" + at_line(args));
    for (const auto& kv : args) {
      const std::string service = r.get<std::string>(kv.first, at + "args", "a service name");
      if (!known_service(service))
        r.fail(at + "args", "unknown service '" + service + "' (sensors, gnss, vision, estimator)");
      if (!kv.second.IsSequence())
        r.fail(at + "args/" + service, "expected a list of arguments" + at_line(kv.second));
      for (const auto& a : kv.second)
        extra[service].push_back(r.get<std::string>(a, at + "args/" + service, "an argument"));
    }
  }
  for (const auto& [service, unused] : extra)
    if (std::find(services.begin(), services.end(), service) == services.end())
      r.fail(at + "services", "sources/args for '" + service + "', which the vehicle does not run");
  for (const auto& s : services) m.services.push_back({id, s, dds, chief, start_s, stop_s, extra[s]});
}

}  // namespace

std::string_view to_string(RestartPolicy p) {
  switch (p) {
    case RestartPolicy::never:
      return "never";
    case RestartPolicy::on_failure:
      return "on-failure";
    case RestartPolicy::always:
      return "always";
  }
  return "?";
}

ManifestError::ManifestError(std::string file, std::string field, const std::string& what)
    : std::runtime_error(file + ": " + (field.empty() ? "" : field + ": ") + what),
      file_(std::move(file)),
      field_(std::move(field)) {}

std::vector<std::string> default_services(bool chief) {
  return chief ? kKnownServices : std::vector<std::string>{"gnss"};
}

Manifest load_manifest(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ManifestError(path.string(), "", "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_manifest(text.str(), path);
}

Manifest parse_manifest(std::string_view yaml, const std::filesystem::path& path) {
  const Reader r(path);
  YAML::Node parsed;
  try {
    parsed = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    r.fail("", std::string("not valid YAML: ") + e.what());
  }
  const YAML::Node& root = parsed;
  if (!root.IsMap()) r.fail("", "expected a map of manifest fields (name, scenario, vehicles, ...)");
  r.known_fields(root, "", kTopFields);
  const std::filesystem::path dir = path.parent_path();
  Manifest m;
  m.path = path;
  m.name = root["name"] ? r.name(root["name"], "name") : path.stem().string();
  if (!root["name"] && !valid_name(m.name))
    r.fail("name", "missing, and the file's stem '" + m.name + "' is no name");
  if (!root["scenario"]) r.fail("scenario", "missing (path of the scenario YAML, relative to the manifest)");
  m.scenario = r.get<std::string>(root["scenario"], "scenario", "the path of a scenario YAML");
  if (std::filesystem::path(m.scenario).is_relative() && std::filesystem::exists(dir / m.scenario))
    m.scenario = (dir / m.scenario).string();
  if (!std::filesystem::is_regular_file(m.scenario)) r.fail("scenario", m.scenario + " does not exist");
  if (root["domain"]) m.domain = r.integer(root["domain"], "domain", 0, 232);
  if (root["clock_rate"]) m.rate = r.number(root["clock_rate"], "clock_rate", 0.01, 1000.0, "");
  if (root["duration_s"]) m.duration_s = r.number(root["duration_s"], "duration_s", 0.0, 1e7, " s");
  if (root["max_restarts"]) m.max_restarts = r.integer(root["max_restarts"], "max_restarts", 0, 1000);
  if (root["restart_delay_s"])
    m.restart_delay_s = r.number(root["restart_delay_s"], "restart_delay_s", 0.0, 600.0, " s");
  if (root["monitor"]) m.monitor = r.get<bool>(root["monitor"], "monitor", "true or false");
  if (root["restart"]) {
    const std::string p = r.one_of(root["restart"], "restart", {"never", "on-failure", "always"});
    m.restart = p == "never"    ? RestartPolicy::never
                : p == "always" ? RestartPolicy::always
                                : RestartPolicy::on_failure;
  }
  const YAML::Node vehicles = root["vehicles"];
  if (!vehicles || !vehicles.IsSequence() || vehicles.size() == 0)
    r.fail("vehicles", "expected a list of vehicles (id, role, dds, services)");
  for (std::size_t i = 0; i < vehicles.size(); ++i) read_vehicle(r, vehicles[i], i, dir, m);
  return m;
}

std::string resolve_source_paths(const std::string& spec, const std::filesystem::path& manifest_dir) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return spec;
  const std::string kind = spec.substr(0, colon);
  if (kind != "ubx" && kind != "rtcm3" && kind != "rinex" && kind != "images" && kind != "video") return spec;
  std::string out = spec.substr(0, colon + 1), rest = spec.substr(colon + 1);
  for (std::size_t start = 0; start <= rest.size();) {
    const std::size_t end = std::min(rest.find(',', start), rest.size());
    std::string item = rest.substr(start, end - start);
    if (!item.empty() && std::filesystem::path(item).is_relative() &&
        std::filesystem::exists(manifest_dir / item))
      item = (manifest_dir / item).string();
    out += (start > 0 ? "," : "") + item;
    start = end + 1;
  }
  return out;
}

double run_duration_s(const Manifest& m, double scenario_duration_s) {
  return m.duration_s > 0 ? std::min(m.duration_s, scenario_duration_s) : scenario_duration_s;
}

}  // namespace coopnav::launch
