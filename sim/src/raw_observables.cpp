#include "coopnav/sim/raw_observables.hpp"

#include <cmath>
#include <stdexcept>

#include "coopnav/core/frames.hpp"
#include "coopnav/gnss/time.hpp"

namespace coopnav::sim {

gnss::ObservableSimOptions observable_options(const Scenario& s, std::uint64_t seed) {
  gnss::ObservableSimOptions o;
  o.seed = seed * 7919 + 17;
  o.galileo = false;
  o.second_frequency = true;
  o.elevation_mask_deg = s.gnss.elevation_mask_deg;
  o.shared_error_origin_gps_ns = gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s);
  return o;
}

gnss::CdgnssOptions cdgnss_engine_options(const Scenario&) {
  gnss::CdgnssOptions options;
  options.mode = gnss::CdgnssMode::moving_base;
  options.frequencies = 2;
  options.gps = true;
  options.galileo = false;
  return options;
}

gnss::GpsTimeNs cooperative_epoch_gps_ns(const Scenario& s, long k) {
  const double t = static_cast<double>(k) / s.cooperative.rate_hz;
  return gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s) +
         static_cast<gnss::GpsTimeNs>(std::llround(t * 1e9));
}

VehicleReceiver::VehicleReceiver(const Scenario& s, const gnss::NavigationData& nav, std::uint64_t seed,
                                 const std::string& vehicle_id)
    : scenario_(s), t0_ns_(gnss::gps_time_from_week_tow(s.gps_week, s.start_tow_s)) {
  std::size_t index = 0;
  for (std::size_t i = 0; i < s.vehicles.size(); ++i)
    if (s.vehicles[i].id == vehicle_id) {
      vehicle_ = &s.vehicles[i];
      index = i;
    }
  if (vehicle_ == nullptr)
    throw std::invalid_argument("vehicle '" + vehicle_id + "' is not in scenario " + s.name);
  chief_ = vehicle_->role == Role::chief;
  const gnss::ObservableSimOptions o = observable_options(s, seed);
  simulator_ = std::make_unique<gnss::ObservableSimulator>(nav, o);
  receiver_ = simulator_->add_receiver(o.seed * 1'000'003ULL + index + 1);
}

VehicleReceiver::~VehicleReceiver() = default;

gnss::ObservationEpoch VehicleReceiver::observe(double t_s) {
  const TruthState x = truth_at(*vehicle_->path, scenario_.origin, t_s);
  const Eigen::Vector3d r = core::ecef_from_geodetic(x.lat_rad, x.lon_rad, x.height_m);
  const Eigen::Vector3d v = core::C_en(x.lat_rad, x.lon_rad) * x.v_ned_mps;
  return simulator_->observe(receiver_, t0_ns_ + static_cast<gnss::GpsTimeNs>(std::llround(t_s * 1e9)), r, v,
                             chief_ ? 2 : 1);
}

}  // namespace coopnav::sim
