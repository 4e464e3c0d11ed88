#include "coopnav/gnss/observation.hpp"

#include "rtklib_abi.hpp"

namespace coopnav::gnss {

const char* signal_code_name(std::uint8_t rtklib_code) {
  if (rtklib_code == 0 || rtklib_code > MAXCODE) return "";
  return code2obs(rtklib_code);
}

}  // namespace coopnav::gnss
