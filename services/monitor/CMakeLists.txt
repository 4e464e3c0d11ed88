# The monitor service: its core (no DDS, no Protobuf, no simulator), its output formats, and the
# bus adapter.
coopnav_library(NAME monitor_service
  SOURCES src/core.cpp src/report.cpp src/node.cpp
  PUBLIC_LIBS coopnav::bus coopnav::service_reasons
  PRIVATE_LIBS coopnav::core coopnav::service_json coopnav::msgs)
add_subdirectory(tests)
