# The monitor service: its core (no DDS, no Protobuf, no simulator), its output formats, the
# bus adapter, and the live views: the Foxglove WebSocket server and the web ground station.
find_package(nlohmann_json 3 REQUIRED)
coopnav_library(NAME monitor_service
  SOURCES src/core.cpp src/report.cpp src/node.cpp src/foxglove.cpp
  PUBLIC_LIBS coopnav::bus coopnav::service_reasons
  PRIVATE_LIBS coopnav::core coopnav::service_json coopnav::msgs coopnav::record coopnav::web
               nlohmann_json::nlohmann_json)
add_subdirectory(tests)
