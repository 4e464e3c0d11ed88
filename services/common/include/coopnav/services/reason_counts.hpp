// Refusals counted per stable reason id ("estimator.stale_imu", "cdgnss.over_capacity",
// "monitor.bad_status", "bus.decode_failed"), as every service reports them on vehicle/status.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace coopnav::services {

// Counts per reason id, in the order of first use; a zero count adds nothing.
class ReasonCounts {
 public:
  void add(std::string_view id, std::uint64_t n = 1);
  void add(const ReasonCounts& other);
  std::uint64_t of(std::string_view id) const;
  const std::vector<std::pair<std::string, std::uint64_t>>& all() const { return counts_; }
  std::uint64_t total() const;

 private:
  std::vector<std::pair<std::string, std::uint64_t>> counts_;
};

}  // namespace coopnav::services
