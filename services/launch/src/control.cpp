#include "coopnav/services/launch/control.hpp"

#include <sstream>

namespace coopnav::launch {

ParsedControl parse_control(std::string_view line) {
  std::istringstream in{std::string(line)};
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  const char* usage = "expected 'add ID [VENDOR]' or 'remove ID'";
  ParsedControl out;
  if (words.size() < 2 || (words[0] != "add" && words[0] != "remove")) {
    out.error = usage;
    return out;
  }
  ControlRequest r;
  r.verb = words[0] == "add" ? ControlRequest::Verb::add : ControlRequest::Verb::remove;
  r.vehicle = words[1];
  if (words.size() > (r.verb == ControlRequest::Verb::add ? 3u : 2u)) {
    out.error = usage;
    return out;
  }
  if (words.size() == 3) r.dds = words[2];
  if (r.dds != "cyclone" && r.dds != "fastdds") {
    out.error = "vendor '" + r.dds + "': expected cyclone or fastdds";
    return out;
  }
  out.request = r;
  return out;
}

std::string format_control(const ControlRequest& r) {
  return r.verb == ControlRequest::Verb::add ? "add " + r.vehicle + " " + r.dds : "remove " + r.vehicle;
}

std::string control_path(std::string_view manifest_name, std::string_view given,
                         std::string_view runtime_dir) {
  if (!given.empty()) return std::string(given);
  return std::string(runtime_dir.empty() ? "/tmp" : runtime_dir) + "/coopnav-launch-" +
         std::string(manifest_name) + ".ctl";
}

void LineBuffer::append(std::string_view bytes) { pending_.append(bytes); }

std::optional<std::string> LineBuffer::next_line() {
  for (;;) {
    const std::size_t pos = pending_.find('\n');
    if (pos == std::string::npos) {
      if (!dropping_ && pending_.size() > max_) {
        ++overflows_;
        dropping_ = true;
      }
      if (dropping_) pending_.clear();
      return std::nullopt;
    }
    std::string line = pending_.substr(0, pos);
    pending_.erase(0, pos + 1);
    if (dropping_) {  // the tail of an overlong line
      dropping_ = false;
      continue;
    }
    if (line.size() > max_) {
      ++overflows_;
      continue;
    }
    return line;
  }
}

std::string LineBuffer::take_rest() {
  std::string rest = dropping_ ? std::string() : std::move(pending_);
  pending_.clear();
  dropping_ = false;
  return rest;
}

}  // namespace coopnav::launch
