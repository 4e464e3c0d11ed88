# RTKLIB: Debian's librtklib-dev ships libRTKLib.so without its header. scripts/setup
# extracts rtklib.h from Debian's rtklib source package into .cache/rtklib.
#
# The library was built with the feature defines below. They change the layout of
# obsd_t, prcopt_t, nav_t, ...: compiling without them corrupts memory silently,
# so gnss/src/rtklib_abi.hpp checks the sizes with static_assert.

set(COOPNAV_RTKLIB_CACHE "${PROJECT_SOURCE_DIR}/.cache/rtklib" CACHE PATH
    "Folder with rtklib.h and test/data from Debian's rtklib source package")
find_library(RTKLIB_LIBRARY NAMES RTKLib rtklib)
if(NOT RTKLIB_LIBRARY)
  message(FATAL_ERROR "libRTKLib not found: install librtklib-dev (run scripts/setup)")
endif()
if(NOT EXISTS "${COOPNAV_RTKLIB_CACHE}/rtklib.h")
  message(FATAL_ERROR "${COOPNAV_RTKLIB_CACHE}/rtklib.h missing: run scripts/setup")
endif()

set(COOPNAV_RTKLIB_DEFINES ENAGLO ENAQZS ENAGAL ENACMP ENAIRN NFREQ=5 NEXOBS=3 TRACE
    CACHE STRING "Feature defines Debian's libRTKLib was built with (do not change)")

add_library(coopnav::rtklib INTERFACE IMPORTED)
target_include_directories(coopnav::rtklib SYSTEM INTERFACE "${COOPNAV_RTKLIB_CACHE}")
target_compile_definitions(coopnav::rtklib INTERFACE ${COOPNAV_RTKLIB_DEFINES})
target_link_libraries(coopnav::rtklib INTERFACE "${RTKLIB_LIBRARY}" Threads::Threads m)
