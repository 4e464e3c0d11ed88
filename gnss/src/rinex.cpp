#include "coopnav/gnss/rinex.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "plain_file.hpp"
#include "rtklib_convert.hpp"

namespace coopnav::gnss {
namespace {

struct ObsFile {
  obs_t obs{};
  ~ObsFile() { freeobs(&obs); }
};

// RTKLIB's str2num: the number in columns [at, at + n) of the line, 0 when there is none.
double column_number(const std::string& line, std::size_t at, std::size_t n) {
  if (at >= line.size()) return 0.0;
  std::string field = line.substr(at, n);
  std::replace(field.begin(), field.end(), 'D', 'E');
  std::replace(field.begin(), field.end(), 'd', 'E');
  return std::strtod(field.c_str(), nullptr);
}

// True when RTKLIB's str2time would read a time from columns [at, at + n): six numbers.
bool column_time(const std::string& line, std::size_t at, std::size_t n) {
  if (at >= line.size()) return false;
  const std::string field = line.substr(at, n);
  double v[6];
  return std::sscanf(field.c_str(), "%lf %lf %lf %lf %lf %lf", v, v + 1, v + 2, v + 3, v + 4, v + 5) == 6;
}

// RTKLIB 2.4.3 reads an epoch's satellites into arrays of MAXOBS without bounding the count the
// epoch line gives (upstream RTKLIB issue #796): a file with a larger count is refused before
// RTKLIB reads it. The epoch lines are found as RTKLIB finds them: after the header, a line
// starting with '>' (RINEX 3) or one whose columns 0-25 hold a time (RINEX 2).
void check_epoch_counts(const std::string& path, const std::string& shown) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  double version = 0.0;
  bool header = true;
  for (long number = 1; std::getline(in, line); ++number) {
    if (header) {
      if (line.size() > 60 && line.compare(60, 20, "RINEX VERSION / TYPE") == 0)
        version = column_number(line, 0, 9);
      if (line.size() > 60 && line.compare(60, 13, "END OF HEADER") == 0) header = false;
      continue;
    }
    const bool v2 = version <= 2.99;
    const double count = column_number(line, v2 ? 29 : 32, 3);
    if (count <= MAXOBS) continue;
    if (v2 ? column_time(line, 0, 26) : !line.empty() && line[0] == '>') {
      throw std::runtime_error("'" + shown + "' line " + std::to_string(number) + ": an epoch of " +
                               std::to_string(static_cast<long>(count)) + " satellites, more than the " +
                               std::to_string(MAXOBS) + " RTKLIB reads");
    }
  }
}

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
  check_epoch_counts(plain.path(), path);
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
