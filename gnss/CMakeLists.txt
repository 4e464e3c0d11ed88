coopnav_library(NAME gnss
  SOURCES
    src/navigation_data.cpp
    src/observation.cpp
    src/rtklib_convert.cpp
    src/spp.cpp
    src/spp_rinex.cpp
    src/cdgnss.cpp
    src/rinex.cpp
    src/cdgnss_rinex.cpp
    src/receiver.cpp
    src/byte_stream.cpp
    src/observable_simulator.cpp
    src/code_observables.cpp
    src/plain_file.cpp
    src/rtklib_callbacks.cpp
    src/solution_file.cpp
  PUBLIC_LIBS coopnav::core Eigen3::Eigen
  PRIVATE_LIBS coopnav::rtklib)

add_subdirectory(tests)
