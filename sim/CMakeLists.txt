coopnav_library(NAME sim
  SOURCES
    src/formation.cpp
  PUBLIC_LIBS coopnav::estimator coopnav::gnss coopnav::vision)

add_subdirectory(tests)
