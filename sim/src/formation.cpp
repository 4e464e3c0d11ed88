#include "coopnav/sim/formation.hpp"

#include <cmath>

namespace coopnav::sim {

std::vector<Eigen::Vector3d> deputy_offsets_ned_m(const FormationGeometry& g, double heading_rad,
                                                  int deputy_count) {
  std::vector<Eigen::Vector3d> offsets;
  if (deputy_count < 1) return offsets;
  offsets.reserve(static_cast<std::size_t>(deputy_count));
  for (int j = 0; j < deputy_count; ++j) {
    // One deputy sits on the formation centre; N spread evenly from -1/2 to +1/2 of the separation
    // (for two, exactly -0.5 and 0.5: the paper's cases keep their geometry to the bit).
    const double side = deputy_count == 1 ? 0.0 : static_cast<double>(j) / (deputy_count - 1) - 0.5;
    const double bearing = heading_rad + g.centre_angle_rad + side * g.separation_rad;
    const double horizontal = g.range_m * std::cos(g.elevation_rad);
    offsets.emplace_back(horizontal * std::cos(bearing), horizontal * std::sin(bearing),
                         -g.range_m * std::sin(g.elevation_rad));
  }
  return offsets;
}

}  // namespace coopnav::sim
