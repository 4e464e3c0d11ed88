// JsonLine: one JSON object written on one line, for the services' machine-readable output
// (--json, --log-format json). Strings are escaped (quotes, backslash, control characters as
// \uXXXX); a non-finite number is written as null, so every line is valid JSON.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace coopnav::services {

// `s` as a JSON string literal, quotes included.
std::string json_quote(std::string_view s);
// `v` as a JSON number ("%.*g" with `digits` significant digits), or null when not finite.
std::string json_number(double v, int digits = 6);
// `v` with `decimals` decimals ("%.*f"), or null when not finite.
std::string json_fixed(double v, int decimals);

class JsonLine {
 public:
  JsonLine& add(std::string_view key, std::string_view value);
  JsonLine& add(std::string_view key, const char* value) { return add(key, std::string_view(value)); }
  JsonLine& add(std::string_view key, const std::string& value) { return add(key, std::string_view(value)); }
  JsonLine& add(std::string_view key, double value, int digits = 6);
  JsonLine& add(std::string_view key, std::int64_t value);
  JsonLine& add(std::string_view key, std::uint64_t value);
  JsonLine& add(std::string_view key, int value) { return add(key, static_cast<std::int64_t>(value)); }
  JsonLine& add(std::string_view key, bool value);
  JsonLine& add_null(std::string_view key);
  // A value already in JSON (an array or object built by the caller).
  JsonLine& add_raw(std::string_view key, std::string_view json);
  // A number with a fixed number of decimals ("%.*f"), or null when not finite.
  JsonLine& add_fixed(std::string_view key, double value, int decimals);
  // The same in exponent notation ("%.*e").
  JsonLine& add_sci(std::string_view key, double value, int decimals);

  // The object, without a newline.
  std::string str() const { return body_ + "}"; }

 private:
  void key(std::string_view k);
  std::string body_ = "{";
};

// A log line as a JSON object: {"event":"log","level":...,"service":...,"msg":...}.
std::string json_log_line(std::string_view service, std::string_view level, std::string_view message);

}  // namespace coopnav::services
