// RINEX observation (FUZZ_RINEX_OBS) or navigation files through coopnav's readers (RTKLIB's
// RINEX reader behind them), from a scratch file as the readers take a path.
#include <cstdint>
#include <exception>
#include <span>

#include "coopnav/gnss/navigation_data.hpp"
#include "coopnav/gnss/rinex.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace coopnav;
#ifdef FUZZ_RINEX_OBS
  const std::string path = fuzz::write_scratch("input.obs", std::span(data, size));
  try {
    const gnss::RinexObservations obs = gnss::read_rinex_observations(path);
    (void)obs.epochs.size();
  } catch (const std::exception&) {
    // refused with a message: the reader's contract
  }
#else
  const std::string path = fuzz::write_scratch("input.nav", std::span(data, size));
  try {
    const gnss::NavigationData nav = gnss::NavigationData::from_rinex(path);
    (void)nav;
  } catch (const std::exception&) {
  }
#endif
  return 0;
}
