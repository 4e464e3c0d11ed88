// Satellite identity shared by every gnss type.
#pragma once

#include <cstdint>
#include <string>

namespace coopnav::gnss {

enum class Constellation : std::uint8_t { gps, glonass, galileo, beidou, qzss, sbas, irnss };

struct SatelliteId {
  Constellation system = Constellation::gps;
  int prn = 0;  // PRN / slot number within the constellation (RINEX numbering)

  friend bool operator==(const SatelliteId&, const SatelliteId&) = default;
};

// RINEX-style name: "G05", "E11", "C30", "R07", "J02", "S28", "I03".
std::string to_string(SatelliteId id);

}  // namespace coopnav::gnss
