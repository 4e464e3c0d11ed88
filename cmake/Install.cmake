# `cmake --install build --prefix P`: the coopnav binary, its shared libraries (installed by
# coopnav_install_library), the scenarios, the deploy/ configurations and the RINEX navigation
# files the scenarios name. The layout under share/coopnav is the source tree's, so relative
# paths inside the data (a swarm manifest's scenario:) hold in both.

install(TARGETS coopnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

set(_data ${CMAKE_INSTALL_DATADIR}/coopnav)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/sim/scenarios/ DESTINATION ${_data}/sim/scenarios)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/ DESTINATION ${_data}/deploy)

# Every "rtklib:NAME" an installed file names, and the scenario reader's default.
file(GLOB_RECURSE _yaml CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/scenarios/*.yaml ${PROJECT_SOURCE_DIR}/deploy/*.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_yaml})
set(_nav_files brdc1820.10n)
foreach(file IN LISTS _yaml)
  file(STRINGS ${file} _lines REGEX "rtklib:")
  string(REGEX MATCHALL "rtklib:[A-Za-z0-9._-]+" _refs "${_lines}")
  foreach(ref IN LISTS _refs)
    string(REPLACE "rtklib:" "" name "${ref}")
    list(APPEND _nav_files ${name})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES _nav_files)
list(TRANSFORM _nav_files PREPEND "${COOPNAV_RTKLIB_CACHE}/test/data/rinex/")
install(FILES ${_nav_files} DESTINATION ${_data}/data/rtklib)
