coopnav_library(NAME sim
  SOURCES
    src/formation.cpp
    src/trajectory.cpp
    src/scenario.cpp
    src/sensors.cpp
  PUBLIC_LIBS coopnav::estimator coopnav::gnss coopnav::vision
  PRIVATE_LIBS yaml-cpp coopnav::geographiclib)

add_subdirectory(tests)
