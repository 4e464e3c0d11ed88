#include "coopnav/services/reason_counts.hpp"

namespace coopnav::services {

void ReasonCounts::add(std::string_view id, std::uint64_t n) {
  if (n == 0) return;
  for (auto& [k, v] : counts_)
    if (k == id) {
      v += n;
      return;
    }
  counts_.emplace_back(std::string(id), n);
}

void ReasonCounts::add(const ReasonCounts& other) {
  for (const auto& [k, v] : other.all()) add(k, v);
}

std::uint64_t ReasonCounts::of(std::string_view id) const {
  for (const auto& [k, v] : counts_)
    if (k == id) return v;
  return 0;
}

std::uint64_t ReasonCounts::total() const {
  std::uint64_t n = 0;
  for (const auto& [k, v] : counts_) n += v;
  return n;
}

}  // namespace coopnav::services
