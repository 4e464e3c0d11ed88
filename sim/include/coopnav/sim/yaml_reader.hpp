// Reading typed fields from a YAML configuration with one error style,
// "FILE: FIELD: what was expected", shared by scenarios and vehicle files.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>

namespace coopnav::sim {

// The document of a YAML file. Throws std::runtime_error "FILE: cannot read the file" or
// "FILE: not valid YAML (what at line N)".
inline YAML::Node load_yaml_file(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot read the file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": not valid YAML (" + e.msg + " at line " +
                             std::to_string(e.mark.line + 1) + ")");
  }
}

// Child of a map node; a missing parent gives an empty node instead of throwing.
inline YAML::Node child(const YAML::Node& n, const char* key) {
  if (n && n.IsMap()) return n[key];
  return YAML::Node();
}

class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::runtime_error(file_ + ": " + field + ": " + what);
  }

  double number(const YAML::Node& n, const std::string& field, double fallback, bool required = false) const {
    if (!n || n.IsNull()) {
      if (required) fail(field, "missing (expected a number)");
      return fallback;
    }
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, "expected a number, got '" + scalar_text(n) + "'");
    }
    if (!std::isfinite(v)) fail(field, "must be finite");
    return v;
  }

  double positive(const YAML::Node& n, const std::string& field, double fallback) const {
    const double v = number(n, field, fallback);
    if (v <= 0.0) fail(field, "must be > 0");
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& field, bool fallback) const {
    if (!n || n.IsNull()) return fallback;
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
      fail(field, "expected true or false, got '" + scalar_text(n) + "'");
    return v;
  }

  std::string text(const YAML::Node& n, const std::string& field, const std::string& fallback,
                   bool required = false) const {
    if (!n || n.IsNull()) {
      if (required) fail(field, "missing (expected text)");
      return fallback;
    }
    if (!n.IsScalar()) fail(field, "expected text");
    return n.as<std::string>();
  }

  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& field, const Eigen::Vector3d& fallback) const {
    if (!n || n.IsNull()) return fallback;
    if (!n.IsSequence() || n.size() != 3) fail(field, "expected a list of 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = number(n[i], field + "[" + std::to_string(i) + "]", 0.0, true);
    return v;
  }

  std::optional<Eigen::Vector3d> optional_vec3(const YAML::Node& n, const std::string& field) const {
    if (!n || n.IsNull()) return std::nullopt;
    return vec3(n, field, Eigen::Vector3d::Zero());
  }

  // Refuses a key of map `n` that is not in `allowed` (a misspelt field would otherwise be
  // silently replaced by its default).
  void only_keys(const YAML::Node& n, const std::string& field,
                 std::initializer_list<const char*> allowed) const {
    if (!n || n.IsNull()) return;
    if (!n.IsMap()) fail(field.empty() ? "(top level)" : field, "expected a map of fields");
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(field.empty() ? key : field + "." + key, "unknown field (expected one of: " + list + ")");
      }
    }
  }

 private:
  static std::string scalar_text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : "(not a scalar)"; }
  std::string file_;
};

}  // namespace coopnav::sim
