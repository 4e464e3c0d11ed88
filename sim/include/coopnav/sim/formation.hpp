// Formation geometry of the paper's Fig. 4: deputies placed relative to the chief
// by range r, elevation mu, formation-centre angle chi and separation delta-chi.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace coopnav::sim {

struct FormationGeometry {
  double range_m = 100.0;         // r_j, chief -> deputy
  double elevation_rad = 0.0;     // mu_j, deputy above the chief for mu > 0
  double centre_angle_rad = 0.0;  // chi, from the chief's forward axis, clockwise seen from above
  double separation_rad = 0.0;    // delta-chi between the outermost deputies (0 for one deputy)
};

// NED offsets r_sd^n of the deputies for a chief heading psi. One deputy sits on the formation
// centre; N >= 2 are spread evenly over the separation, deputy j at horizontal bearing
// psi + chi + (j / (N - 1) - 1/2) delta-chi, so two sit at psi + chi -/+ delta-chi/2
// (paper-notes.md) and the outermost of N are delta-chi apart. deputy_count < 1 gives none.
std::vector<Eigen::Vector3d> deputy_offsets_ned_m(const FormationGeometry& g, double heading_rad,
                                                  int deputy_count);

}  // namespace coopnav::sim
