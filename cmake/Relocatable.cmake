# Nothing we build names the source or the build tree, so an installed prefix can move and
# `strings` on it shows no path of the machine that built it.
#
# - Compiled code: __FILE__ and the debug information name files relative to the trees.
# - Installed programs find their libraries through $ORIGIN and their data at
#   bin/../share/coopnav (coopnav/sim/data_dir.hpp); CMake rewrites the build RPATH on install.
# - Programs in the build tree find their data the same way: build/share/coopnav holds links
#   to the source tree's scenarios and configurations and to RTKLIB's test data.

foreach(dir IN ITEMS CMAKE_INSTALL_BINDIR CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_DATADIR)
  if(IS_ABSOLUTE "${${dir}}")
    message(FATAL_ERROR "${dir}=${${dir}}: a relocatable install needs a path relative to the prefix")
  endif()
endforeach()

# The last matching map wins, so the build tree (often inside the source tree) comes last.
add_compile_options(
  "-ffile-prefix-map=${PROJECT_SOURCE_DIR}=."
  "-ffile-prefix-map=${COOPNAV_RTKLIB_CACHE}=rtklib"
  "-ffile-prefix-map=${PROJECT_BINARY_DIR}=build")

file(RELATIVE_PATH COOPNAV_LIB_FROM_BIN "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
file(RELATIVE_PATH COOPNAV_DATA_FROM_BIN "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_DATADIR}/coopnav")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${COOPNAV_LIB_FROM_BIN}")

# build/share/coopnav, laid out as PREFIX/share/coopnav (see Install.cmake).
cmake_path(ABSOLUTE_PATH COOPNAV_DATA_FROM_BIN BASE_DIRECTORY "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" NORMALIZE
           OUTPUT_VARIABLE COOPNAV_BUILD_DATA_DIR)
file(MAKE_DIRECTORY "${COOPNAV_BUILD_DATA_DIR}/sim" "${COOPNAV_BUILD_DATA_DIR}/data")
foreach(link IN ITEMS
    "${PROJECT_SOURCE_DIR}/sim/scenarios|sim/scenarios"
    "${PROJECT_SOURCE_DIR}/deploy|deploy"
    "${COOPNAV_RTKLIB_CACHE}/test/data/rinex|data/rtklib")
  string(REPLACE "|" ";" link "${link}")
  list(GET link 0 target)
  list(GET link 1 name)
  file(REMOVE "${COOPNAV_BUILD_DATA_DIR}/${name}")
  file(CREATE_LINK "${target}" "${COOPNAV_BUILD_DATA_DIR}/${name}" SYMBOLIC)
endforeach()
