// Private: the one way coopnav code includes rtklib.h.
//
// Debian's libRTKLib.so was compiled with -DENAGLO -DENAQZS -DENAGAL -DENACMP
// -DENAIRN -DNFREQ=5 -DNEXOBS=3 -DTRACE (cmake/RTKLIB.cmake adds them). Without
// them the structs below have other sizes and every call corrupts memory, so the
// build stops here instead. The expected sizes are those of the objects the
// library exports (`nm -S libRTKLib.so`: prcopt_default 0x1438, solopt_default 0xd0).
#pragma once

#include <rtklib.h>

static_assert(sizeof(prcopt_t) == 5176,
              "rtklib.h compiled without Debian's feature defines (ENAGLO ENAQZS ENAGAL ENACMP "
              "ENAIRN NFREQ=5 NEXOBS=3): prcopt_t does not match libRTKLib.so");
static_assert(sizeof(solopt_t) == 208,
              "rtklib.h compiled without Debian's feature defines: solopt_t does not match libRTKLib.so");
static_assert(NFREQ == 5 && NEXOBS == 3, "libRTKLib.so was built with NFREQ=5 NEXOBS=3");
