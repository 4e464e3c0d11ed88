# The simulation's sources for the live services (a scenario's sensors, GNSS epochs and
# cooperative halves on the bus). Simulation only: no flight service links it.
coopnav_library(NAME sim_live
  SOURCES src/sources.cpp
  PUBLIC_LIBS coopnav::sim coopnav::bus coopnav::sensors_service
  PRIVATE_LIBS coopnav::msgs coopnav::service_common)
add_subdirectory(tests)
