// libRTKLib.so leaves three user-interface hooks undefined; every program that
// links it must provide them. coopnav reports progress itself, so they are silent.
#include "rtklib_abi.hpp"

extern "C" {
int showmsg(const char* /*format*/, ...) { return 0; }
void settspan(gtime_t /*ts*/, gtime_t /*te*/) {}
void settime(gtime_t /*time*/) {}
}
