#include "coopnav/gnss/rinex.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <thread>

#include "plain_file.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

struct ObsFile {
  obs_t obs{};
  ~ObsFile() { freeobs(&obs); }
};

}  // namespace

RinexObservations read_rinex_observations(const std::string& path, std::uint8_t receiver) {
  if (std::FILE* f = std::fopen(path.c_str(), "r")) {
    std::fclose(f);
  } else {
    throw std::runtime_error("cannot open RINEX observation file '" + path + "'");
  }
  ObsFile file;
  auto sta = std::make_unique<sta_t>();  // sta_t is large and zero-initialised
  const PlainFile plain(path);
  if (readrnx(plain.path().c_str(), receiver, "", &file.obs, nullptr, sta.get()) <= 0 || file.obs.n <= 0) {
    throw std::runtime_error("'" + path + "' holds no RINEX observations");
  }
  sortobs(&file.obs);
  RinexObservations out;
  out.approx_position_ecef_m = Eigen::Vector3d(sta->pos[0], sta->pos[1], sta->pos[2]);
  out.marker_name = sta->name;
  const obsd_t* data = file.obs.data;
  for (int i = 0; i < file.obs.n;) {
    int n = 1;
    while (i + n < file.obs.n && timediff(data[i + n].time, data[i].time) == 0.0) ++n;
    ObservationEpoch epoch;
    rtk::from_obsd_epoch(data + i, n, &epoch);
    out.epochs.push_back(std::move(epoch));
    i += n;
  }
  return out;
}

std::size_t replay(const std::vector<ObservationEpoch>& epochs, double speed,
                   const std::function<bool(const ObservationEpoch&)>& on_epoch) {
  std::size_t delivered = 0;
  const auto start = std::chrono::steady_clock::now();
  for (const ObservationEpoch& epoch : epochs) {
    if (speed > 0.0 && !epochs.empty()) {
      const double elapsed_data_s = static_cast<double>(epoch.t_gps_ns - epochs.front().t_gps_ns) * 1e-9;
      std::this_thread::sleep_until(start + std::chrono::duration<double>(elapsed_data_s / speed));
    }
    ++delivered;
    if (!on_epoch(epoch)) break;
  }
  return delivered;
}

}  // namespace coopnav::gnss
