# What every service shares: conversions between the gnss library's types and coopnav.v1
# messages at the bus edge, and the log (text or JSON lines).
coopnav_library(NAME service_common
  SOURCES src/raw_messages.cpp src/log.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::msgs)
# JSON lines for the services' machine-readable output (--json, --log-format json); no dependency.
coopnav_library(NAME service_json
  SOURCES src/json_line.cpp)
add_subdirectory(tests)
