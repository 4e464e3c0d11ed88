#include "coopnav/estimator/update_outcome.hpp"

namespace coopnav::estimator {

const char* to_string(Source s) {
  switch (s) {
    case Source::imu:
      return "imu";
    case Source::pseudorange:
      return "pseudorange";
    case Source::magnetometer:
      return "magnetometer";
    case Source::cooperative:
      return "cooperative";
    case Source::position_velocity:
      return "position_velocity";
    case Source::zero_velocity:
      return "zero_velocity";
    case Source::non_holonomic:
      return "non_holonomic";
    case Source::count:
      break;
  }
  return "unknown";
}

const char* to_string(Reason r) {
  switch (r) {
    case Reason::none:
      return "fused";
    case Reason::not_initialized:
      return "filter not initialized";
    case Reason::non_finite_input:
      return "NaN or Inf in the input";
    case Reason::time_backwards:
      return "stamp not after the previous IMU stamp";
    case Reason::absurd_value:
      return "value outside physical limits";
    case Reason::too_old:
      return "older than the history horizon";
    case Reason::ahead_of_state:
      return "stamped after the latest IMU sample";
    case Reason::gate_rejected:
      return "chi-square innovation gate";
    case Reason::bad_geometry:
      return "degenerate geometry";
    case Reason::too_few_rows:
      return "no usable rows";
    case Reason::disabled:
      return "source or deputy disabled";
    case Reason::numerical_failure:
      return "numerical failure";
    case Reason::imu_gap:
      return "IMU gap (propagated in sub-steps)";
    case Reason::count:
      break;
  }
  return "unknown";
}

std::uint64_t SourceCounters::rejected_total() const {
  std::uint64_t n = 0;
  for (std::size_t i = 1; i < rejected.size(); ++i) n += rejected[i];
  return n;
}

}  // namespace coopnav::estimator
