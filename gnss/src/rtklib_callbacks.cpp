// libRTKLib.so leaves three user-interface hooks undefined; every program that
// links it must provide them. coopnav reports progress itself, so they are silent.
//
// It also gets a faster time_str. Debian builds RTKLIB with -DTRACE, so every orbit and
// clock function formats its time for trace() (`trace(4, "...", time_str(t, 3))`) before
// trace() finds tracing off: that sprintf was about 70 % of the CPU of a satellite state
// (perf on BM_CodeObservablesEpoch). The nested calls of one satellite state format the same
// time several times; this definition, which the dynamic linker binds ahead of the library's
// own, formats each (time, digits) once per thread with RTKLIB's own time2str and returns the
// same text, in a per-thread buffer like RTKLIB's static one.
#include <limits>

#include "rtklib_abi.hpp"

extern "C" {
int showmsg(const char* /*format*/, ...) { return 0; }
void settspan(gtime_t /*ts*/, gtime_t /*te*/) {}
void settime(gtime_t /*time*/) {}

char* time_str(gtime_t t, int n) {
  thread_local gtime_t last{};
  thread_local int last_n = std::numeric_limits<int>::min();  // no call yet
  thread_local char text[64];
  if (n != last_n || t.time != last.time || t.sec != last.sec) {
    time2str(t, text, n);
    last = t;
    last_n = n;
  }
  return text;
}
}
