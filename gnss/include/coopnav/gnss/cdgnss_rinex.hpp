// The CDGNSS engine over recorded RINEX files: one chief (base) and one deputy
// (rover) observation file, fed to the engine as two live streams would be.
#pragma once

#include <string>
#include <vector>

#include "coopnav/gnss/cdgnss.hpp"

namespace coopnav::gnss {

struct CdgnssRinexRun {
  std::vector<CdgnssBaseline> baselines;
  DeputyHealth health;
  ChiefHealth chief_health;
  std::size_t chief_epochs = 0, deputy_epochs = 0;
};

// In kinematic and static modes a zero options.base_ecef_m is replaced by the
// base file's APPROX POSITION XYZ. Throws std::runtime_error naming a file that
// cannot be read, std::invalid_argument for unusable options.
struct RinexNavFixes {
  bool clamp_galileo_accuracy = false;  // NavigationData::clamp_galileo_accuracy()
};

CdgnssRinexRun run_cdgnss_rinex(const std::string& base_obs, const std::string& rover_obs,
                                const std::vector<std::string>& nav_files, CdgnssOptions options,
                                const RinexNavFixes& fixes = {});

}  // namespace coopnav::gnss
