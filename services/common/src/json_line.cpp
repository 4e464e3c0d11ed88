#include "coopnav/services/json_line.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace coopnav::services {

std::string json_quote(std::string_view s) {
  // nlohmann-json's escaping; a byte that is not UTF-8 becomes U+FFFD, so the line stays JSON.
  return nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string json_number(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string json_fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "null";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void JsonLine::key(std::string_view k) {
  if (body_.size() > 1) body_ += ',';
  body_ += json_quote(k);
  body_ += ':';
}

JsonLine& JsonLine::add(std::string_view k, std::string_view value) {
  key(k);
  body_ += json_quote(value);
  return *this;
}

JsonLine& JsonLine::add(std::string_view k, double value, int digits) {
  key(k);
  body_ += json_number(value, digits);
  return *this;
}

JsonLine& JsonLine::add(std::string_view k, std::int64_t value) {
  key(k);
  body_ += std::to_string(value);
  return *this;
}

JsonLine& JsonLine::add(std::string_view k, std::uint64_t value) {
  key(k);
  body_ += std::to_string(value);
  return *this;
}

JsonLine& JsonLine::add(std::string_view k, bool value) {
  key(k);
  body_ += value ? "true" : "false";
  return *this;
}

JsonLine& JsonLine::add_null(std::string_view k) {
  key(k);
  body_ += "null";
  return *this;
}

JsonLine& JsonLine::add_raw(std::string_view k, std::string_view json) {
  key(k);
  body_ += json;
  return *this;
}

JsonLine& JsonLine::add_fixed(std::string_view k, double value, int decimals) {
  key(k);
  body_ += json_fixed(value, decimals);
  return *this;
}

JsonLine& JsonLine::add_sci(std::string_view k, double value, int decimals) {
  key(k);
  if (!std::isfinite(value)) {
    body_ += "null";
    return *this;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*e", decimals, value);
  body_ += buf;
  return *this;
}

std::string json_log_line(std::string_view service, std::string_view level, std::string_view message) {
  return JsonLine().add("event", "log").add("level", level).add("service", service).add("msg", message).str();
}

}  // namespace coopnav::services
