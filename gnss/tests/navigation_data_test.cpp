// Satellite positions from RTKLIB against an independent implementation of the
// GPS broadcast orbit equations (IS-GPS-200, 20.3.3.4.3) on the same record of
// the GEONET navigation file.
#include "coopnav/gnss/navigation_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "coopnav/core/earth.hpp"
#include "coopnav/testing/data.hpp"

namespace coopnav::gnss {
namespace {

constexpr double kMuGps = 3.986005e14;  // m^3/s^2, IS-GPS-200
using core::earth::kRotationRate_radps;
using core::earth::kSpeedOfLight_mps;

// The first ephemeris record of a RINEX 2 GPS navigation file: its 29 numbers.
std::vector<double> first_record(const std::string& path, int* prn) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.find("END OF HEADER") == std::string::npos) {
  }
  std::vector<double> values;
  for (int row = 0; row < 8 && std::getline(in, line); ++row) {
    for (char& ch : line) ch = (ch == 'D') ? 'E' : ch;
    if (row == 0) *prn = std::stoi(line.substr(0, 2));
    const std::size_t first = row == 0 ? 22 : 3;  // 19-char fields after the epoch / indent
    for (std::size_t pos = first; pos + 19 <= line.size() + 1 && pos < line.size(); pos += 19) {
      const std::string field = line.substr(pos, 19);
      if (field.find_first_not_of(' ') == std::string::npos) continue;
      values.push_back(std::stod(field));
    }
  }
  return values;
}

struct Kepler {
  double af0, af1, af2, crs, dn, m0, cuc, e, cus, sqrt_a, toe, cic, omega0, cis, i0, crc, omega, omega_dot,
      idot, week;
};

Kepler parse(const std::vector<double>& v) {
  if (v.size() < 22) throw std::runtime_error("short ephemeris record");
  // v: af0 af1 af2 | iode crs dn m0 | cuc e cus sqrtA | toe cic OMEGA0 cis | i0 crc omega OMEGADOT | idot l2
  // week
  return Kepler{v[0],  v[1],  v[2],  v[4],  v[5],  v[6],  v[7],  v[8],  v[9],  v[10],
                v[11], v[12], v[13], v[14], v[15], v[16], v[17], v[18], v[19], v[21]};
}

// Position (ECEF, m) and clock (s, with the relativistic correction) at GPS time of week t.
void broadcast_orbit(const Kepler& k, double t, double xyz[3], double* clock) {
  const double a = k.sqrt_a * k.sqrt_a;
  const double n = std::sqrt(kMuGps / (a * a * a)) + k.dn;
  const double tk = t - k.toe;
  const double mk = k.m0 + n * tk;
  double ek = mk;
  for (int i = 0; i < 50; ++i) ek = mk + k.e * std::sin(ek);
  const double vk = std::atan2(std::sqrt(1.0 - k.e * k.e) * std::sin(ek), std::cos(ek) - k.e);
  const double phi = vk + k.omega;
  const double s2 = std::sin(2 * phi), c2 = std::cos(2 * phi);
  const double uk = phi + k.cus * s2 + k.cuc * c2;
  const double rk = a * (1.0 - k.e * std::cos(ek)) + k.crs * s2 + k.crc * c2;
  const double ik = k.i0 + k.cis * s2 + k.cic * c2 + k.idot * tk;
  const double xp = rk * std::cos(uk), yp = rk * std::sin(uk);
  const double om = k.omega0 + (k.omega_dot - kRotationRate_radps) * tk - kRotationRate_radps * k.toe;
  xyz[0] = xp * std::cos(om) - yp * std::cos(ik) * std::sin(om);
  xyz[1] = xp * std::sin(om) + yp * std::cos(ik) * std::cos(om);
  xyz[2] = yp * std::sin(ik);
  const double dt = tk;  // toc == toe for these records
  *clock = k.af0 + k.af1 * dt + k.af2 * dt * dt -
           2.0 * std::sqrt(kMuGps * a) * k.e * std::sin(ek) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
}

TEST(NavigationData, BroadcastOrbitMatchesIndependentEquations) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB GEONET navigation file");
  int prn = 0;
  const Kepler k = parse(first_record(nav_path->string(), &prn));
  const NavigationData nav = NavigationData::from_rinex(nav_path->string());
  EXPECT_GT(nav.ephemeris_count(), 20u);

  for (double offset_s : {0.0, 600.0, 1800.0}) {
    const double tow = k.toe + offset_s;
    double expected[3], expected_clock;
    broadcast_orbit(k, tow, expected, &expected_clock);
    const auto state =
        nav.satellite_state({Constellation::gps, prn}, gps_time_from_week_tow(static_cast<int>(k.week), tow));
    ASSERT_TRUE(state.has_value()) << "no state for G" << prn;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(state->r_ecef_m[i], expected[i], 1e-3) << "axis " << i;
    EXPECT_NEAR(state->clock_bias_s, expected_clock, 1e-12);
    // A GPS satellite orbits at about 26560 km and moves at about 3.9 km/s (inertial).
    EXPECT_NEAR(state->r_ecef_m.norm(), 26.56e6, 0.3e6);
    EXPECT_GT(state->v_ecef_mps.norm(), 1.0e3);
  }
}

TEST(NavigationData, NoEphemerisGivesNoState) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB GEONET navigation file");
  const NavigationData nav = NavigationData::from_rinex(nav_path->string());
  // Ten days after the file: no ephemeris is valid.
  EXPECT_FALSE(nav.satellite_state({Constellation::gps, 1}, gps_time_from_week_tow(1318, 0.0)).has_value());
  EXPECT_FALSE(
      nav.satellite_state({Constellation::galileo, 1}, gps_time_from_week_tow(1316, 525600.0)).has_value());
}

TEST(NavigationData, IonosphereUtcParametersAreReadSetAndRefused) {
  const auto nav_path = testing::data_file(testing::rtklib_test_data_dir(), "rinex/07590920.05n");
  COOPNAV_REQUIRE_DATA(nav_path, "RTKLIB GEONET navigation file");
  const NavigationData nav = NavigationData::from_rinex(nav_path->string());
  const auto held = nav.ionosphere_utc();
  ASSERT_EQ(held.size(), 1u);  // the file's header: GPS ION ALPHA / ION BETA
  const IonosphereUtc& gps = held.front();
  EXPECT_EQ(gps.constellation, Constellation::gps);
  EXPECT_DOUBLE_EQ(gps.ionosphere[0], 1.1180e-08);
  EXPECT_DOUBLE_EQ(gps.ionosphere[7], -1.3110e+05);

  NavigationData other;
  EXPECT_TRUE(other.ionosphere_utc().empty());
  ASSERT_TRUE(other.set_ionosphere_utc(gps));
  ASSERT_EQ(other.ionosphere_utc().size(), 1u);
  EXPECT_EQ(other.ionosphere_utc().front(), gps);

  // Galileo keeps three coefficients; GLONASS and SBAS broadcast none; NaN is refused.
  IonosphereUtc gal;
  gal.constellation = Constellation::galileo;
  gal.ionosphere = {61.5, 0.2, 0.003, 0, 0, 0, 0, 0};
  EXPECT_EQ(ionosphere_parameter_count(Constellation::galileo), 4u);
  EXPECT_EQ(ionosphere_parameter_count(Constellation::glonass), 0u);
  ASSERT_TRUE(other.set_ionosphere_utc(gal));
  EXPECT_EQ(other.ionosphere_utc().size(), 2u);
  IonosphereUtc glo;
  glo.constellation = Constellation::glonass;
  glo.utc[0] = 1e-9;
  EXPECT_FALSE(other.set_ionosphere_utc(glo));
  IonosphereUtc bad = gps;
  bad.ionosphere[2] = std::nan("");
  EXPECT_FALSE(other.set_ionosphere_utc(bad));
  EXPECT_EQ(other.ionosphere_utc().front(), gps);  // unchanged

  // copy_ionosphere_utc takes what `from` holds and leaves the rest.
  NavigationData copy;
  copy.set_ionosphere_utc(gal);
  copy.copy_ionosphere_utc(nav);
  EXPECT_EQ(copy.ionosphere_utc().size(), 2u);
}

TEST(NavigationData, MissingFileIsAClearError) {
  try {
    (void)NavigationData::from_rinex("/nonexistent/brdc.nav");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/brdc.nav"), std::string::npos);
  }
}

}  // namespace
}  // namespace coopnav::gnss
