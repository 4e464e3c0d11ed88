// The YAML readers: scenario (sim::load_scenario), vehicle file (cli::load_vehicle_config) and
// swarm manifest (launch::parse_manifest). FUZZ_YAML picks one. A malformed file must be refused
// with an exception that names the file and field; anything else (a crash, UB) is a finding.
#include <cstdint>
#include <exception>
#include <span>
#include <string_view>

#include "fuzz_support.hpp"

#if FUZZ_YAML == 1
#include "coopnav/sim/scenario.hpp"
#elif FUZZ_YAML == 2
#include "vehicle_config.hpp"
#else
#include "coopnav/services/launch/manifest.hpp"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
  try {
#if FUZZ_YAML == 1
    const std::string path = fuzz::write_scratch("scenario.yaml", std::span(data, size));
    (void)sim::load_scenario(path);
#elif FUZZ_YAML == 2
    const std::string path = fuzz::write_scratch("vehicle.yaml", std::span(data, size));
    (void)cli::load_vehicle_config(path);
#else
    const std::string_view yaml(reinterpret_cast<const char*>(data), size);
    (void)launch::parse_manifest(yaml, fuzz::scratch_dir() / "swarm.yaml");
#endif
  } catch (const std::exception&) {
  }
  return 0;
}
