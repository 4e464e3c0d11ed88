#include "coopnav/gnss/navigation_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <optional>
#include <stdexcept>

#include "navigation_data_impl.hpp"
#include "plain_file.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {

std::string to_string(SatelliteId id) {
  char letter = '?';
  switch (id.system) {
    case Constellation::gps:
      letter = 'G';
      break;
    case Constellation::glonass:
      letter = 'R';
      break;
    case Constellation::galileo:
      letter = 'E';
      break;
    case Constellation::beidou:
      letter = 'C';
      break;
    case Constellation::qzss:
      letter = 'J';
      break;
    case Constellation::sbas:
      letter = 'S';
      break;
    case Constellation::irnss:
      letter = 'I';
      break;
  }
  char buf[8];
  std::snprintf(buf, sizeof buf, "%c%02d", letter, id.prn);
  return buf;
}

NavigationData::NavigationData() : impl_(std::make_unique<Impl>()) {}
NavigationData::~NavigationData() = default;
NavigationData::NavigationData(NavigationData&&) noexcept = default;
NavigationData& NavigationData::operator=(NavigationData&&) noexcept = default;

NavigationData NavigationData::from_rinex(const std::string& path) {
  return from_rinex(std::vector<std::string>{path});
}

NavigationData NavigationData::from_rinex(const std::vector<std::string>& paths) {
  NavigationData data;
  for (const std::string& path : paths) {
    if (std::FILE* f = std::fopen(path.c_str(), "r")) {
      std::fclose(f);
    } else {
      throw std::runtime_error("cannot open RINEX navigation file '" + path + "'");
    }
    const PlainFile plain(path);
    if (readrnx(plain.path().c_str(), 0, "", nullptr, &data.impl_->nav, nullptr) <= 0) {
      throw std::runtime_error("'" + path + "' is not a readable RINEX navigation file");
    }
  }
  uniqnav(&data.impl_->nav);
  return data;
}

std::size_t NavigationData::ephemeris_count() const {
  return static_cast<std::size_t>(impl_->nav.n + impl_->nav.ng + impl_->nav.ns);
}

namespace {

// Appends to an RTKLIB array that freenav() releases with free(): grows with realloc.
template <typename T>
bool append(T** data, int* n, int* nmax, const T& value) {
  if (*n >= *nmax) {
    const int grown = *nmax <= 0 ? 64 : *nmax * 2;
    void* p = std::realloc(*data, sizeof(T) * static_cast<std::size_t>(grown));
    if (p == nullptr) return false;
    *data = static_cast<T*>(p);
    *nmax = grown;
  }
  (*data)[(*n)++] = value;
  return true;
}

}  // namespace

bool NavigationData::add(const Ephemeris& ephemeris) {
  nav_t& nav = impl_->nav;
  if (const auto* k = std::get_if<KeplerEphemeris>(&ephemeris)) {
    eph_t e{};
    if (!rtk::to_eph(*k, &e)) return false;
    for (int i = 0; i < nav.n; ++i) {
      eph_t& old = nav.eph[i];
      if (old.sat == e.sat && old.iode == e.iode && timediff(old.toe, e.toe) == 0.0 && old.code == e.code) {
        old = e;
        return true;
      }
    }
    return append(&nav.eph, &nav.n, &nav.nmax, e);
  }
  const auto& g = std::get<GlonassEphemeris>(ephemeris);
  geph_t e{};
  if (!rtk::to_geph(g, &e)) return false;
  for (int i = 0; i < nav.ng; ++i) {
    geph_t& old = nav.geph[i];
    if (old.sat == e.sat && old.iode == e.iode && timediff(old.toe, e.toe) == 0.0) {
      old = e;
      return true;
    }
  }
  if (!append(&nav.geph, &nav.ng, &nav.ngmax, e)) return false;
  // GLONASS FDMA: code biases and wavelengths need the channel per slot.
  if (g.satellite.prn >= 1 && g.satellite.prn <= MAXPRNGLO)
    nav.glo_fcn[g.satellite.prn - 1] = g.frequency_channel + 8;
  return true;
}

std::size_t NavigationData::clamp_galileo_accuracy() {
  constexpr int kLargestSisaIndex = 125;  // 6 m; 126..254 spare, 255 "no accuracy prediction"
  nav_t& nav = impl_->nav;
  std::size_t changed = 0;
  for (int i = 0; i < nav.n; ++i) {
    if (satsys(nav.eph[i].sat, nullptr) == SYS_GAL && nav.eph[i].sva > kLargestSisaIndex) {
      nav.eph[i].sva = kLargestSisaIndex;
      ++changed;
    }
  }
  return changed;
}

namespace {

// Where RTKLIB keeps a constellation's ionosphere and UTC parameters.
struct IonosphereUtcArrays {
  double* ionosphere = nullptr;
  std::size_t ionosphere_count = 0;
  double* utc = nullptr;
};

std::optional<IonosphereUtcArrays> ionosphere_utc_arrays(nav_t& nav, Constellation c) {
  switch (c) {
    case Constellation::gps:
      return IonosphereUtcArrays{nav.ion_gps, 8, nav.utc_gps};
    case Constellation::galileo:
      return IonosphereUtcArrays{nav.ion_gal, 4, nav.utc_gal};
    case Constellation::qzss:
      return IonosphereUtcArrays{nav.ion_qzs, 8, nav.utc_qzs};
    case Constellation::beidou:
      return IonosphereUtcArrays{nav.ion_cmp, 8, nav.utc_cmp};
    case Constellation::irnss:
      return IonosphereUtcArrays{nav.ion_irn, 8, nav.utc_irn};
    case Constellation::glonass:
    case Constellation::sbas:
      return std::nullopt;
  }
  return std::nullopt;
}

constexpr Constellation kWithIonosphereUtc[] = {Constellation::gps, Constellation::galileo,
                                                Constellation::qzss, Constellation::beidou,
                                                Constellation::irnss};

bool any_nonzero(const std::array<double, 8>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return x != 0.0; });
}

}  // namespace

bool IonosphereUtc::has_ionosphere() const { return any_nonzero(ionosphere); }
bool IonosphereUtc::has_utc() const { return any_nonzero(utc); }

std::size_t ionosphere_parameter_count(Constellation c) {
  nav_t probe{};
  const auto a = ionosphere_utc_arrays(probe, c);
  return a ? a->ionosphere_count : 0;
}

std::vector<IonosphereUtc> NavigationData::ionosphere_utc() const {
  std::vector<IonosphereUtc> out;
  for (const Constellation c : kWithIonosphereUtc) {
    const auto a = ionosphere_utc_arrays(impl_->nav, c);
    IonosphereUtc p;
    p.constellation = c;
    std::copy(a->ionosphere, a->ionosphere + a->ionosphere_count, p.ionosphere.begin());
    std::copy(a->utc, a->utc + p.utc.size(), p.utc.begin());
    if (p.has_ionosphere() || p.has_utc()) out.push_back(p);
  }
  return out;
}

bool NavigationData::set_ionosphere_utc(const IonosphereUtc& p) {
  const auto a = ionosphere_utc_arrays(impl_->nav, p.constellation);
  if (!a) return false;
  const auto finite = [](double x) { return std::isfinite(x); };
  if (!std::all_of(p.ionosphere.begin(), p.ionosphere.end(), finite) ||
      !std::all_of(p.utc.begin(), p.utc.end(), finite)) {
    return false;
  }
  std::copy(p.ionosphere.begin(), p.ionosphere.begin() + static_cast<long>(a->ionosphere_count),
            a->ionosphere);
  std::copy(p.utc.begin(), p.utc.end(), a->utc);
  return true;
}

void NavigationData::copy_ionosphere_utc(const NavigationData& other) {
  for (const IonosphereUtc& p : other.ionosphere_utc()) set_ionosphere_utc(p);
}

// RTKLIB b34 setseleph(SYS_GAL, sel): 0 I/NAV, 1 F/NAV.
void select_galileo_message(GalileoMessage message) {
  setseleph(SYS_GAL, message == GalileoMessage::fnav ? 1 : 0);
}

GalileoMessage selected_galileo_message() {
  return getseleph(SYS_GAL) == 1 ? GalileoMessage::fnav : GalileoMessage::inav;
}

std::vector<Ephemeris> NavigationData::ephemerides() const {
  std::vector<Ephemeris> out;
  const nav_t& nav = impl_->nav;
  out.reserve(static_cast<std::size_t>(nav.n + nav.ng));
  for (int i = 0; i < nav.n; ++i) {
    KeplerEphemeris k;
    if (rtk::from_eph(nav.eph[i], &k)) out.emplace_back(k);
  }
  for (int i = 0; i < nav.ng; ++i) {
    GlonassEphemeris g;
    if (rtk::from_geph(nav.geph[i], &g)) out.emplace_back(g);
  }
  return out;
}

std::optional<SatelliteState> NavigationData::satellite_state(SatelliteId id, GpsTimeNs t_tx_gps_ns) const {
  const int sat = rtk::to_rtklib_sat(id);
  if (sat <= 0) return std::nullopt;
  const gtime_t t = rtk::to_gtime(t_tx_gps_ns);
  double rs[6] = {}, dts[2] = {}, var = 0.0;
  int svh = 0;
  if (!satpos(t, t, sat, EPHOPT_BRDC, &impl_->nav, rs, dts, &var, &svh) || svh < 0) {
    return std::nullopt;
  }
  SatelliteState s;
  s.r_ecef_m = Eigen::Vector3d(rs[0], rs[1], rs[2]);
  s.v_ecef_mps = Eigen::Vector3d(rs[3], rs[4], rs[5]);
  s.clock_bias_s = dts[0];
  s.clock_drift_sps = dts[1];
  s.variance_m2 = var;
  s.health = svh;
  return s;
}

}  // namespace coopnav::gnss
