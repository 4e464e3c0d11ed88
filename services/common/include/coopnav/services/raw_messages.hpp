// Conversions at the bus edge between the gnss library's types and coopnav.v1 messages:
// raw observation epochs (gnss/raw) and broadcast ephemerides (gnss/ephemeris).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "coopnav/gnss/ephemeris.hpp"
#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/observation.hpp"
#include "coopnav/v1/gnss_ephemeris.pb.h"
#include "coopnav/v1/gnss_raw.pb.h"

namespace coopnav::services {

void to_message(const gnss::ObservationEpoch& e, v1::GnssRawEpoch& out);

// What from_message dropped from a received epoch.
struct RawRejects {
  std::uint64_t satellites = 0;  // unknown constellation, PRN out of range, duplicates
  std::uint64_t signals = 0;     // slot out of range, code unknown
};

// nullopt (and *why set) when the epoch as a whole is unusable: no time tag, too many
// satellites for one receiver. Bad satellites and signals are dropped and counted.
std::optional<gnss::ObservationEpoch> from_message(const v1::GnssRawEpoch& m, RawRejects& rejects,
                                                   std::string* why);

void to_message(const gnss::KeplerEphemeris& k, v1::GnssEphemeris& out);
void to_message(const gnss::GlonassEphemeris& g, v1::GnssEphemeris& out);
void to_message(const gnss::Ephemeris& e, v1::GnssEphemeris& out);

// nullopt (and *why set) for an ephemeris the navigation data cannot use: not an orbit
// (ionosphere/UTC), unknown constellation, PRN out of range, non-finite or absurd elements.
std::optional<gnss::Ephemeris> from_message(const v1::GnssEphemeris& m, std::string* why);

// Subject key on gnss/ephemeris: "G05", Galileo per message "E11/inav" or "E11/fnav".
std::string ephemeris_key(const gnss::Ephemeris& e);

// One constellation's broadcast ionosphere/UTC parameters on gnss/ephemeris, key "iono/GPS".
void to_message(const gnss::IonosphereUtc& p, v1::GnssEphemeris& out);
std::string ionosphere_utc_key(gnss::Constellation c);
// nullopt (and *why set) when `m` holds no usable parameters: not ionosphere/UTC, a
// constellation without them, too many values, non-finite values.
std::optional<gnss::IonosphereUtc> ionosphere_utc_from_message(const v1::GnssEphemeris& m, std::string* why);

// "G05" style subject key of a satellite.
std::string satellite_key(const gnss::SatelliteId& id);

}  // namespace coopnav::services
