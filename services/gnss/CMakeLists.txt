# The gnss service (no DDS, no Protobuf, no simulator in the cores): a vehicle's raw publisher
# (receiver epochs and orbits -> gnss/raw, gnss/fix, gnss/ephemeris) and the chief's CDGNSS, each
# a core and its bus adapter.
coopnav_library(NAME gnss_service
  SOURCES src/raw_publisher_core.cpp src/raw_publisher_node.cpp
          src/cdgnss_core.cpp src/cdgnss_node.cpp src/gnss_messages.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::bus coopnav::service_reasons
  PRIVATE_LIBS coopnav::service_common)
add_subdirectory(tests)
