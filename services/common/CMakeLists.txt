# What every service shares: conversions between the gnss library's types and coopnav.v1
# messages at the bus edge, and the log (text or JSON lines).
coopnav_library(NAME service_common
  SOURCES src/raw_messages.cpp src/log.cpp
  PUBLIC_LIBS coopnav::gnss coopnav::msgs)
# JSON lines for the services' machine-readable output (--json, --log-format json); no dependency.
coopnav_library(NAME service_json
  SOURCES src/json_line.cpp)
# Refusals counted per reason id: every service core's (no dependency, so that a core stays free of
# DDS and Protobuf).
coopnav_library(NAME service_reasons
  SOURCES src/reason_counts.cpp)
add_subdirectory(tests)
