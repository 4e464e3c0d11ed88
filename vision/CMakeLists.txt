coopnav_library(NAME vision
  SOURCES
    src/pinhole.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS coopnav::opencv)

add_subdirectory(tests)
