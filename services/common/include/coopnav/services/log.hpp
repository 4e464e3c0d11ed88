// The services' log: one line per event on stdout, as text ("estimator: aligned at ...", what
// an operator reads) or as JSON lines (--log-format json: {"unix_ns":..,"service":..,"level":..,
// "msg":..}, what a log collector reads). The format is chosen once, at the command's start.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace coopnav::services {

enum class LogFormat { text, json };
enum class LogLevel { info, warning, error };

// "text" or "json"; throws std::invalid_argument for anything else.
LogFormat parse_log_format(std::string_view name);
void set_log_format(LogFormat f);
LogFormat log_format();

// info goes to stdout, warning and error to stderr; each line is flushed.
void log(LogLevel level, std::string_view service, std::string_view message);
inline void log_info(std::string_view service, std::string_view message) {
  log(LogLevel::info, service, message);
}
inline void log_warning(std::string_view service, std::string_view message) {
  log(LogLevel::warning, service, message);
}
inline void log_error(std::string_view service, std::string_view message) {
  log(LogLevel::error, service, message);
}

// printf into a std::string (for log messages with numbers).
std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));

// `text` as a JSON string literal, quotes included (control characters escaped, invalid UTF-8
// bytes replaced by U+FFFD so that the line stays valid JSON).
std::string json_string(std::string_view text);

}  // namespace coopnav::services
