// The running launcher's control requests: `coopnav launch MANIFEST --add ID [--vehicle-dds V]`
// and `--remove ID` write one line ("add ID VENDOR", "remove ID") to the launcher's control FIFO.
// Parsing and line framing here are plain functions over text; the FIFO itself is processes.hpp's.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coopnav::launch {

struct ControlRequest {
  enum class Verb { add, remove };
  Verb verb = Verb::add;
  std::string vehicle;
  std::string dds = "cyclone";  // add: the vendor the vehicle runs on
};

struct ParsedControl {
  std::optional<ControlRequest> request;
  std::string error;  // why the line is no request, when it is none
};

// "add ID [VENDOR]" or "remove ID", words separated by blanks. The vendor is checked here
// (cyclone or fastdds); whether ID may be added or removed is the supervisor's call.
ParsedControl parse_control(std::string_view line);
// The line a request travels as (without the newline).
std::string format_control(const ControlRequest& r);

// The control FIFO of a manifest's launcher: `given` when not empty, else
// RUNTIME_DIR/coopnav-launch-NAME.ctl with RUNTIME_DIR $XDG_RUNTIME_DIR (`runtime_dir`) or /tmp.
std::string control_path(std::string_view manifest_name, std::string_view given,
                         std::string_view runtime_dir);

// Splits a byte stream into lines. A line longer than max_line_bytes is dropped whole and counted.
class LineBuffer {
 public:
  explicit LineBuffer(std::size_t max_line_bytes = 4096) : max_(max_line_bytes) {}
  void append(std::string_view bytes);
  // The next complete line without its '\n', if any.
  std::optional<std::string> next_line();
  // What is left without a newline (a child's last words), emptied.
  std::string take_rest();
  std::size_t overflows() const { return overflows_; }

 private:
  std::size_t max_;
  std::string pending_;
  bool dropping_ = false;  // inside an overlong line: skip to its newline
  std::size_t overflows_ = 0;
};

}  // namespace coopnav::launch
