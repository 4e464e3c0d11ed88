// RINEX observation files (v2 and v3, read by RTKLIB) as coopnav epochs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "coopnav/gnss/observation.hpp"

namespace coopnav::gnss {

struct RinexObservations {
  std::vector<ObservationEpoch> epochs;  // in time order
  Eigen::Vector3d approx_position_ecef_m =
      Eigen::Vector3d::Zero();  // header APPROX POSITION XYZ (0 if absent)
  std::string marker_name;
};

// Reads a whole observation file (gzip-compressed files too). receiver is the
// RTKLIB receiver number stamped on every epoch (1 rover / deputy, 2 base / chief).
// Throws std::runtime_error naming the file when it cannot be read or holds no epoch.
RinexObservations read_rinex_observations(const std::string& path, std::uint8_t receiver = 1);

// Hands the epochs to on_epoch in order. speed 0 replays as fast as possible;
// speed 1 paces them in real time by their time tags (2 = twice as fast...).
// Stops early when on_epoch returns false. Returns the number of epochs delivered.
std::size_t replay(const std::vector<ObservationEpoch>& epochs, double speed,
                   const std::function<bool(const ObservationEpoch&)>& on_epoch);

}  // namespace coopnav::gnss
