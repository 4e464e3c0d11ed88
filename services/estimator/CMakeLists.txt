# The estimator service: its core (no DDS, no Protobuf, no simulator; the batch simulator drives
# it too), and the bus adapter.
coopnav_library(NAME estimator_core
  SOURCES src/core.cpp src/sensor_alignment.cpp
  PUBLIC_LIBS coopnav::estimator coopnav::gnss coopnav::service_reasons)
coopnav_library(NAME estimator_service
  SOURCES src/node.cpp
  PUBLIC_LIBS coopnav::estimator_core coopnav::bus
  PRIVATE_LIBS coopnav::service_common)
add_subdirectory(tests)
