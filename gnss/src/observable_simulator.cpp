#include "coopnav/gnss/observable_simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "coopnav/core/earth.hpp"
#include "coopnav/core/units.hpp"
#include "navigation_data_impl.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

// First-order Gauss-Markov process, exact discretisation.
struct GaussMarkov {
  double value = 0.0;
  GpsTimeNs t = 0;
  bool started = false;
  double step(GpsTimeNs now, double sigma, double tau_s, std::mt19937_64& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    if (!started) {
      value = sigma * n(rng);
      started = true;
    } else {
      const double phi = std::exp(-static_cast<double>(now - t) * 1e-9 / tau_s);
      value = phi * value + sigma * std::sqrt(std::max(0.0, 1.0 - phi * phi)) * n(rng);
    }
    t = now;
    return value;
  }
};

struct Frequency {
  std::uint8_t code;
  double hz;
};

struct SatelliteTrack {  // one receiver, one satellite
  std::array<long long, 2> ambiguity_cycles{};
  bool has_ambiguity = false;
  GaussMarkov multipath_code, multipath_phase;
  int pending_slip_cycles = 0;
  bool pending_slip = false;
  double lock_time_s = 0.0;
  GpsTimeNs last_seen = 0;
};

struct Receiver {
  std::mt19937_64 rng;
  double clock_bias_s = 0.0;
  GpsTimeNs clock_t = 0;
  bool clock_started = false;
  std::map<int, SatelliteTrack> tracks;  // by RTKLIB satellite number
};

struct SharedError {  // per satellite, common to all receivers
  GaussMarkov atmosphere, orbit_clock;
};

// SplitMix64: a counter-based draw, the same for the same key in every process.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double keyed_normal(std::uint64_t key) {  // Box-Muller from two keyed uniforms
  const double u1 = (static_cast<double>(mix64(key) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = (static_cast<double>(mix64(key ^ 0x5851F42D4C957F2DULL) >> 11) + 0.5) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// First-order Gauss-Markov process on a 1 s grid from an origin whose innovations are
// keyed by (seed, satellite, process, step): a deterministic function of time, linear
// between grid points. Values are advanced from the last step computed (from the origin
// on first use), so a late starter gets the same values as a simulator running since t0.
struct KeyedGaussMarkov {
  long long step = -1;
  double value = 0.0, next = 0.0;
  double at(GpsTimeNs t, GpsTimeNs origin, std::uint64_t key, double sigma, double tau_s) {
    const double x_s = std::max(0.0, static_cast<double>(t - origin) * 1e-9);
    const long long k = static_cast<long long>(std::floor(x_s));
    const double phi = std::exp(-1.0 / tau_s), q = std::sqrt(std::max(0.0, 1.0 - phi * phi));
    if (step < 0) {
      step = 0;
      value = sigma * keyed_normal(key * 1'000'003ULL);
      next = phi * value + sigma * q * keyed_normal(key * 1'000'003ULL + 1);
    }
    while (step < k) {  // calls go forward in time per receiver; an earlier t stays on the current step
      ++step;
      value = next;
      next =
          phi * value + sigma * q * keyed_normal(key * 1'000'003ULL + static_cast<std::uint64_t>(step) + 1);
    }
    const double frac = std::clamp(x_s - static_cast<double>(step), 0.0, 1.0);
    return value + (next - value) * frac;
  }
};

struct KeyedSharedError {
  KeyedGaussMarkov atmosphere, orbit_clock;
};

}  // namespace

struct ObservableSimulator::Impl {
  const NavigationData& nav;
  ObservableSimOptions options;
  std::mt19937_64 shared_rng;
  std::vector<Receiver> receivers;
  std::map<int, SharedError> shared;
  std::map<int, KeyedSharedError> keyed_shared;
  std::vector<int> satellites;  // candidate RTKLIB satellite numbers

  Impl(const NavigationData& n, const ObservableSimOptions& o) : nav(n), options(o), shared_rng(o.seed) {
    for (int prn = 1; prn <= 32 && o.gps; ++prn) satellites.push_back(satno(SYS_GPS, prn));
    for (int prn = 1; prn <= 36 && o.galileo; ++prn) satellites.push_back(satno(SYS_GAL, prn));
  }
};

NavigationData make_nominal_constellation(GpsTimeNs t_gps_ns, double hours, bool gps, bool galileo) {
  struct Design {
    Constellation system;
    int planes, slots;
    double radius_m, inclination_deg, phasing_deg;
  };
  std::vector<Design> designs;
  if (gps) designs.push_back({Constellation::gps, 6, 4, 26'559'700.0, 55.0, 15.0});
  if (galileo) designs.push_back({Constellation::galileo, 3, 8, 29'600'000.0, 56.0, 15.0});
  NavigationData nav;
  const int steps = std::max(1, static_cast<int>(std::ceil(hours / 2.0)) + 1);
  for (const Design& d : designs) {
    const double n_radps = std::sqrt(3.986005e14 / (d.radius_m * d.radius_m * d.radius_m));
    for (int plane = 0; plane < d.planes; ++plane) {
      for (int slot = 0; slot < d.slots; ++slot) {
        const int prn = plane * d.slots + slot + 1;
        const double u0_rad = (slot * 360.0 / d.slots + plane * d.phasing_deg) * core::kDeg_rad;
        for (int step = 0; step < steps; ++step) {
          const GpsTimeNs toe = t_gps_ns + static_cast<GpsTimeNs>(step) * 7200 * kNsPerSecond;
          KeplerEphemeris k;
          k.satellite = {d.system, prn};
          k.iode = k.iodc = step % 1024;
          k.accuracy_index = d.system == Constellation::galileo ? 107 : 0;  // SISA ~3 m / URA 2 m
          k.week = gps_week(toe);
          k.code = d.system == Constellation::galileo ? (1 << 0) | (1 << 2) | (1 << 8) | (1 << 9) : 0;
          k.toe_gps_ns = k.toc_gps_ns = toe;
          k.transmission_gps_ns = toe - 60 * kNsPerSecond;
          k.toe_of_week_s = gps_tow_s(toe);
          k.semi_major_axis_m = d.radius_m;
          k.inclination_rad = d.inclination_deg * core::kDeg_rad;
          // Inertially fixed planes: RTKLIB's OMG0 is referred to the start of the week.
          k.right_ascension_rad = plane * 360.0 / d.planes * core::kDeg_rad;
          k.mean_anomaly_rad = core::wrap_pi(u0_rad + n_radps * static_cast<double>(toe - t_gps_ns) * 1e-9);
          k.fit_interval_h = 4.0;
          nav.add(k);
        }
      }
    }
  }
  return nav;
}

ObservableSimulator::ObservableSimulator(const NavigationData& nav, const ObservableSimOptions& options)
    : impl_(std::make_unique<Impl>(nav, options)) {
  if (!options.gps && !options.galileo) throw std::invalid_argument("ObservableSimOptions: no constellation");
}
ObservableSimulator::~ObservableSimulator() = default;

int ObservableSimulator::add_receiver() {
  return add_receiver(impl_->options.seed * 1'000'003ULL + impl_->receivers.size() + 1);
}

int ObservableSimulator::add_receiver(std::uint64_t receiver_seed) {
  Receiver r;
  r.rng.seed(receiver_seed);
  std::uniform_real_distribution<double> bias(-1e-4, 1e-4);
  r.clock_bias_s = bias(r.rng);
  impl_->receivers.push_back(std::move(r));
  return static_cast<int>(impl_->receivers.size()) - 1;
}

void ObservableSimulator::inject_cycle_slip(int receiver, SatelliteId satellite, int cycles) {
  Receiver& r = impl_->receivers.at(static_cast<std::size_t>(receiver));
  SatelliteTrack& track = r.tracks[rtk::to_rtklib_sat(satellite)];
  track.pending_slip_cycles += cycles;
  track.pending_slip = true;
}

ObservationEpoch ObservableSimulator::observe(int receiver, GpsTimeNs t, const Eigen::Vector3d& r_ecef_m,
                                              const Eigen::Vector3d& v_ecef_mps,
                                              std::uint8_t receiver_number) {
  Impl& m = *impl_;
  const ObservableSimOptions& o = m.options;
  Receiver& rx = m.receivers.at(static_cast<std::size_t>(receiver));
  // Receiver clock: bias integrates a drift that wanders slowly.
  if (rx.clock_started) rx.clock_bias_s += o.clock_drift_sps * static_cast<double>(t - rx.clock_t) * 1e-9;
  rx.clock_t = t;
  rx.clock_started = true;
  const double dtr_s = rx.clock_bias_s;

  ObservationEpoch epoch;
  epoch.receiver = receiver_number;
  // The time tag is receiver time: true time plus the clock bias.
  epoch.t_gps_ns = t + static_cast<GpsTimeNs>(std::llround(dtr_s * 1e9));
  const double rr[3] = {r_ecef_m.x(), r_ecef_m.y(), r_ecef_m.z()};
  double pos[3];
  ecef2pos(rr, pos);
  const nav_t& nav = m.nav.impl().nav;
  std::normal_distribution<double> unit(0.0, 1.0);

  for (int sat : m.satellites) {
    SatelliteId id;
    rtk::from_rtklib_sat(sat, &id);
    // Light time: iterate the transmission time (true GPST), Sagnac by rotating the satellite.
    double tau = 0.075, rho = 0.0;
    std::optional<SatelliteState> s;
    Eigen::Vector3d r_sat;
    for (int it = 0; it < 3; ++it) {
      s = m.nav.satellite_state(id, t - static_cast<GpsTimeNs>(std::llround(tau * 1e9)));
      if (!s) break;
      const double a = core::earth::kRotationRate_radps * tau;
      r_sat =
          Eigen::Vector3d(std::cos(a) * s->r_ecef_m.x() + std::sin(a) * s->r_ecef_m.y(),
                          -std::sin(a) * s->r_ecef_m.x() + std::cos(a) * s->r_ecef_m.y(), s->r_ecef_m.z());
      rho = (r_sat - r_ecef_m).norm();
      tau = rho / core::earth::kSpeedOfLight_mps;
    }
    if (!s) continue;
    const Eigen::Vector3d los = (r_sat - r_ecef_m) / rho;
    const double e[3] = {los.x(), los.y(), los.z()};
    double azel[2];
    satazel(pos, e, azel);
    SatelliteTrack& track = rx.tracks[sat];
    if (azel[1] < o.elevation_mask_deg * core::kDeg_rad) {
      track.has_ambiguity = false;  // set: lock lost, a new ambiguity when it rises again
      track.lock_time_s = 0.0;
      continue;
    }
    const double sin_el = std::sin(azel[1]);
    const gtime_t gt = rtk::to_gtime(t);
    const double iono_l1_m = ionmodel(gt, nav.ion_gps, pos, azel);
    const double tropo_m = tropmodel(gt, pos, azel, 0.7);
    double atmosphere_residual_m = 0.0, orbit_clock_m = 0.0;
    if (o.shared_error_origin_gps_ns > 0) {
      KeyedSharedError& shared = m.keyed_shared[sat];
      const std::uint64_t key = mix64(o.seed) ^ (static_cast<std::uint64_t>(sat) << 40);
      atmosphere_residual_m = shared.atmosphere.at(t, o.shared_error_origin_gps_ns, key,
                                                   o.atmosphere_residual_m, o.shared_error_correlation_s) /
                              sin_el;
      orbit_clock_m = shared.orbit_clock.at(t, o.shared_error_origin_gps_ns, key ^ (1ULL << 63),
                                            o.orbit_clock_error_m, o.shared_error_correlation_s);
    } else {
      SharedError& shared = m.shared[sat];
      atmosphere_residual_m =
          shared.atmosphere.step(t, o.atmosphere_residual_m, o.shared_error_correlation_s, m.shared_rng) /
          sin_el;
      orbit_clock_m =
          shared.orbit_clock.step(t, o.orbit_clock_error_m, o.shared_error_correlation_s, m.shared_rng);
    }
    const double elevation_weight = std::sin(10.0 * core::kDeg_rad) / sin_el;
    const double mp_code_m = track.multipath_code.step(t, o.multipath_code_m * elevation_weight,
                                                       o.multipath_correlation_s, rx.rng);
    const double mp_phase_m = track.multipath_phase.step(t, o.multipath_phase_m * elevation_weight,
                                                         o.multipath_correlation_s, rx.rng);
    // Range rate along the line of sight, with both clock drifts, for the Doppler.
    const double range_rate_mps = los.dot(s->v_ecef_mps - v_ecef_mps) -
                                  core::earth::kSpeedOfLight_mps * s->clock_drift_sps +
                                  core::earth::kSpeedOfLight_mps * o.clock_drift_sps;

    if (!track.has_ambiguity) {
      std::uniform_int_distribution<long long> n(-1'000'000, 1'000'000);
      track.ambiguity_cycles = {n(rx.rng), n(rx.rng)};
      track.has_ambiguity = true;
      track.lock_time_s = 0.0;
    } else {
      track.lock_time_s += static_cast<double>(t - track.last_seen) * 1e-9;
    }
    track.last_seen = t;
    const bool slipped = track.pending_slip;
    if (slipped) {
      track.ambiguity_cycles[0] += track.pending_slip_cycles;
      track.ambiguity_cycles[1] += track.pending_slip_cycles;
      track.pending_slip = false;
      track.pending_slip_cycles = 0;
      track.lock_time_s = 0.0;
    }

    SatelliteObservation obs;
    obs.satellite = id;
    const Frequency freqs[2] = {
        {CODE_L1C, FREQ1},
        id.system == Constellation::gps ? Frequency{CODE_L2W, FREQ2} : Frequency{CODE_L7Q, FREQ7}};
    const int nfreq = o.second_frequency ? 2 : 1;
    const double common_m =
        rho + core::earth::kSpeedOfLight_mps * (dtr_s - s->clock_bias_s) + tropo_m + orbit_clock_m;
    for (int f = 0; f < nfreq; ++f) {
      const double hz = freqs[f].hz;
      const double lambda_m = core::earth::kSpeedOfLight_mps / hz;
      const double iono_m = iono_l1_m * (FREQ1 / hz) * (FREQ1 / hz) + atmosphere_residual_m;
      SignalObservation& sig = obs.signals[static_cast<std::size_t>(f)];
      sig.rtklib_code = freqs[f].code;
      sig.pseudorange_m = common_m + iono_m + mp_code_m + o.code_noise_zenith_m / sin_el * unit(rx.rng);
      const double phase_m = common_m - iono_m + mp_phase_m + o.phase_noise_zenith_m / sin_el * unit(rx.rng);
      sig.carrier_phase_cycles =
          phase_m / lambda_m + static_cast<double>(track.ambiguity_cycles[static_cast<std::size_t>(f)]);
      sig.doppler_hz = static_cast<float>(-range_rate_mps / lambda_m);
      // C/N0 from 35 dB-Hz at the horizon to 50 dB-Hz at zenith.
      sig.cn0_millidbhz = static_cast<std::uint16_t>(std::lround((35.0 + 15.0 * sin_el) * 1000.0));
      sig.loss_of_lock = slipped ? 1 : 0;
      sig.lock_time_s = track.lock_time_s;
    }
    epoch.satellites.push_back(obs);
  }
  return epoch;
}

}  // namespace coopnav::gnss
