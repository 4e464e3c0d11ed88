#include <cstdio>
#include <stdexcept>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/spp.hpp"
#include "navigation_data_impl.hpp"
#include "observation_checks.hpp"
#include "plain_file.hpp"
#include "rtklib_convert.hpp"
#include "spp_internal.hpp"

namespace coopnav::gnss {
namespace {

struct ObsFile {
  obs_t obs{};
  ~ObsFile() { freeobs(&obs); }
};

}  // namespace

SppRun solve_spp_rinex(const std::string& obs_path, const std::string& nav_path, const SppOptions& options) {
  NavigationData nav = NavigationData::from_rinex(nav_path);
  ObsFile file;
  if (std::FILE* f = std::fopen(obs_path.c_str(), "r")) {
    std::fclose(f);
  } else {
    throw std::runtime_error("cannot open RINEX observation file '" + obs_path + "'");
  }
  const PlainFile plain(obs_path);
  if (readrnx(plain.path().c_str(), 1, "", &file.obs, nullptr, nullptr) <= 0 || file.obs.n <= 0) {
    throw std::runtime_error("'" + obs_path + "' holds no RINEX observations");
  }
  sortobs(&file.obs);
  const prcopt_t opt = rtk::spp_options(options);

  SppRun run;
  obsd_t* data = file.obs.data;
  const int total = file.obs.n;
  for (int i = 0; i < total;) {
    int n = 1;
    while (i + n < total && timediff(data[i + n].time, data[i].time) < 1e-6) ++n;
    ++run.epochs;
    std::uint64_t rejected = 0;
    const int kept = rtk::screen_epoch(data + i, n, &rejected);
    if (auto fix = rtk::spp_from_obsd(data + i, kept, nav.impl().nav, opt)) {
      run.fixes.push_back(*fix);
    } else {
      ++run.epochs_failed;
    }
    i += n;
  }
  return run;
}

}  // namespace coopnav::gnss
