# The estimator service: its core (no DDS, no Protobuf, no simulator), and the bus adapter.
coopnav_library(NAME estimator_service
  SOURCES src/core.cpp src/sensor_alignment.cpp src/node.cpp
  PUBLIC_LIBS coopnav::estimator coopnav::gnss coopnav::bus
  PRIVATE_LIBS coopnav::service_common)
add_subdirectory(tests)
