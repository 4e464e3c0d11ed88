# The gnss service: the chief's CDGNSS core (no DDS, no Protobuf, no simulator) and its bus adapter.
coopnav_library(NAME gnss_service
  SOURCES src/cdgnss_core.cpp src/cdgnss_node.cpp src/gnss_messages.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::bus
  PRIVATE_LIBS coopnav::service_common)
add_subdirectory(tests)
