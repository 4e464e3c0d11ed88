// Refusals counted per stable reason id ("cdgnss.over_capacity", "gnss.time_backwards"), as the
// gnss service's cores and nodes report them on vehicle/status.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace coopnav::gnss_service {

// Counts per reason id, in first-seen order; a zero count adds nothing.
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

}  // namespace coopnav::gnss_service
