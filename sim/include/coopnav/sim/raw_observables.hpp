// Raw GNSS observables of one scenario vehicle (gnss::ObservableSimulator), drawn so that
// every process of a run agrees: one constellation (the scenario's navigation file), one
// atmosphere and one set of shared orbit / clock errors keyed by (seed, satellite, time),
// and per-vehicle receiver noise, multipath, ambiguities and clock seeded by the vehicle's
// place in the scenario. The batch runner (fidelity cdgnss) and the live `coopnav gnss`
// service use the same receivers and the same CDGNSS engine options.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "coopnav/gnss/cdgnss.hpp"
#include "coopnav/gnss/observable_simulator.hpp"
#include "coopnav/sim/scenario.hpp"

namespace coopnav::sim {

// GPS (the scenario's navigation file may hold GPS only), L1 + L2 for fast, reliable fixes at
// the cooperative rate, the scenario's mask, shared errors keyed from the scenario's start.
gnss::ObservableSimOptions observable_options(const Scenario& s, std::uint64_t seed);

// Moving base (chief = base, deputy = rover), GPS L1 + L2.
gnss::CdgnssOptions cdgnss_engine_options(const Scenario& s);

// GPS time of cooperative epoch k (k >= 1) of the scenario: t0 + k / rate.
gnss::GpsTimeNs cooperative_epoch_gps_ns(const Scenario& s, long k);

// One vehicle's receiver. nav must outlive it.
class VehicleReceiver {
 public:
  // Throws std::invalid_argument when the vehicle is not in the scenario.
  VehicleReceiver(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed,
                  const std::string& vehicle_id);
  ~VehicleReceiver();
  VehicleReceiver(const VehicleReceiver&) = delete;
  VehicleReceiver& operator=(const VehicleReceiver&) = delete;

  // Observations at scenario time t_s (seconds since the start), the antenna on the vehicle's
  // true path. Calls go forward in time. RTKLIB receiver number 2 for the chief, 1 for a deputy.
  gnss::ObservationEpoch observe(double t_s);
  bool chief() const { return chief_; }

 private:
  const Scenario& scenario_;
  const VehicleSpec* vehicle_ = nullptr;
  bool chief_ = false;
  gnss::GpsTimeNs t0_ns_ = 0;
  std::unique_ptr<gnss::ObservableSimulator> simulator_;
  int receiver_ = 0;
};

}  // namespace coopnav::sim
