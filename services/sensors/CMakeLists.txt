# The sensors service: a vehicle's sensor streams paced by the run clock (core), on the bus (node).
coopnav_library(NAME sensors_service
  SOURCES src/core.cpp src/node.cpp
  PUBLIC_LIBS coopnav::bus Eigen3::Eigen)
add_subdirectory(tests)
