// Where coopnav finds its data: scenarios (sim/scenarios/), deploy/ configurations and the
// RINEX navigation files that scenarios name (data/rtklib/). No path is compiled in, so an
// installed tree can move and a build tree's binary never names the source tree.
#pragma once

#include <filesystem>
#include <string>

namespace coopnav::sim {

// $COOPNAV_DATA_DIR when set and not empty, else <folder of the running program>/../share/coopnav:
// PREFIX/share/coopnav once installed; in a build tree, build/share/coopnav, which the configure
// step fills with links into the source tree and RTKLIB's test data. Empty when the program's own
// path cannot be read.
std::filesystem::path data_dir();

// The navigation file a scenario names: "rtklib:NAME" is DATA_DIR/data/rtklib/NAME (RTKLIB's test
// data); any other name is returned as given (a path, relative to the working directory).
std::string resolve_nav_file(const std::string& name, const std::filesystem::path& data_dir);
std::string resolve_nav_file(const std::string& name);  // with data_dir()

}  // namespace coopnav::sim
